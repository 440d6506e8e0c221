#include "client/compensation_plot.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "client/file_output.h"
#include "client/internal/map_annotation.h"
#include "opencv2/imgproc.hpp"

namespace locus::client {
namespace {

using internal::ToScalar;

constexpr int kLeftMarginPx = 64;
constexpr int kRightMarginPx = 16;
constexpr int kTopMarginPx = 34;
constexpr int kBottomMarginPx = 40;
constexpr double kFontScale = 0.45;
const cv::Scalar kInk(0, 0, 0);

// The vertical axis: the history's errors and corrections, padded, in whole
// 5 cm, at least +-5 cm.
void FitVerticalAxis(const v1::Compensation& compensation, CompensationPlot* plot) {
  double lo = -0.05, hi = 0.05;
  for (const v1::CompensationStep& step : compensation.history()) {
    for (double z : {step.error_m(), step.delta_z_m()}) {
      if (!std::isfinite(z)) continue;
      lo = std::min(lo, z);
      hi = std::max(hi, z);
    }
  }
  plot->min_m = std::floor(lo / 0.05) * 0.05;
  plot->max_m = std::ceil(hi / 0.05) * 0.05;
}

void DrawText(cv::Mat& image, const std::string& text, cv::Point at) {
  cv::putText(image, text, at, cv::FONT_HERSHEY_SIMPLEX, kFontScale, kInk, 1, cv::LINE_AA);
}

void DrawAxes(const v1::Compensation& compensation, CompensationPlot* plot) {
  cv::Mat& image = plot->image;
  const cv::Rect& area = plot->plot_area;
  cv::rectangle(image, area, kInk, 1);
  // Ticks every 5 cm (10 cm beyond a 60 cm span).
  const double tick_m = plot->max_m - plot->min_m > 0.6 ? 0.10 : 0.05;
  for (double z = plot->min_m; z <= plot->max_m + 1e-9; z += tick_m) {
    const int y = plot->PointAt(plot->first_step, z).y;
    cv::line(image, {area.x - 4, y}, {area.x, y}, kInk, 1);
    const double cm = std::round(z * 100.0);
    DrawText(image, cm == 0.0 ? std::string("0") : absl::StrFormat("%+.0f", cm), {4, y + 5});
  }
  const uint64_t span = plot->last_step - plot->first_step;
  const uint64_t step_tick = span > 400 ? 100 : span > 80 ? 50 : span > 20 ? 10 : 1;
  for (uint64_t s = (plot->first_step + step_tick - 1) / step_tick * step_tick;
       s <= plot->last_step; s += step_tick) {
    const int x = plot->PointAt(s, plot->min_m).x;
    cv::line(image, {x, area.br().y}, {x, area.br().y + 4}, kInk, 1);
    DrawText(image, absl::StrCat(s), {x - 10, area.br().y + 18});
  }
  DrawText(image, "step", {area.x + area.width / 2 - 14, area.br().y + 34});
  DrawText(image, "cm", {4, kTopMarginPx - 8});
  DrawText(image,
           absl::StrCat("source ", compensation.source_id(),
                        ": elevation error z_leg - z_map (dots), delta_z (line); "
                        "closed loop shaded; k_p ",
                        compensation.gain_proportional(), ", k_i ", compensation.gain_integral()),
           {kLeftMarginPx, 20});
}

}  // namespace

cv::Point CompensationPlot::PointAt(uint64_t step, double z_m) const {
  const double span = std::max<double>(1.0, static_cast<double>(last_step - first_step));
  const double u = static_cast<double>(step - first_step) / span;
  const double v = (z_m - min_m) / (max_m - min_m);
  return {plot_area.x + static_cast<int>(std::lround(u * (plot_area.width - 1))),
          plot_area.y + static_cast<int>(std::lround((1.0 - v) * (plot_area.height - 1)))};
}

absl::StatusOr<CompensationPlot> RenderCompensationPlot(const v1::Compensation& compensation,
                                                        int width_px, int height_px) {
  if (compensation.history().empty()) {
    return absl::InvalidArgumentError("compensation: no step in the history to plot");
  }
  if (width_px < 200 || height_px < 120) {
    return absl::InvalidArgumentError(
        absl::StrCat("plot size: at least 200 x 120 pixels, got ", width_px, " x ", height_px));
  }
  CompensationPlot plot;
  plot.image = cv::Mat(height_px, width_px, CV_8UC3, ToScalar(kPlotBackgroundBgr));
  plot.plot_area = cv::Rect(kLeftMarginPx, kTopMarginPx, width_px - kLeftMarginPx - kRightMarginPx,
                            height_px - kTopMarginPx - kBottomMarginPx);
  plot.first_step = compensation.history(0).step();
  plot.last_step = compensation.history(compensation.history_size() - 1).step();
  FitVerticalAxis(compensation, &plot);

  // Shade each closed-loop step's column, from midway to its left neighbour
  // to midway to its right one (the ends: the axes).
  const auto& history = compensation.history();
  const auto x_of = [&](int i) { return plot.PointAt(history[i].step(), 0.0).x; };
  for (int i = 0; i < history.size(); ++i) {
    if (!history[i].closed_loop()) continue;
    const int x0 = i == 0 ? plot.plot_area.x : (x_of(i - 1) + x_of(i) + 1) / 2;
    const int x1 =
        i + 1 == history.size() ? plot.plot_area.br().x - 1 : (x_of(i) + x_of(i + 1)) / 2;
    cv::rectangle(plot.image, cv::Point(x0, plot.plot_area.y),
                  cv::Point(x1, plot.plot_area.br().y - 1), ToScalar(kClosedLoopShadeBgr),
                  cv::FILLED);
  }
  cv::line(plot.image, plot.PointAt(plot.first_step, 0.0), plot.PointAt(plot.last_step, 0.0),
           ToScalar(kZeroLineBgr), 1);
  std::vector<cv::Point> delta_z;
  for (const v1::CompensationStep& step : history) {
    delta_z.push_back(plot.PointAt(step.step(), step.delta_z_m()));
  }
  cv::polylines(plot.image, delta_z, false, ToScalar(kDeltaZBgr), 2);
  for (const v1::CompensationStep& step : history) {
    if (!std::isfinite(step.error_m())) continue;
    cv::circle(plot.image, plot.PointAt(step.step(), step.error_m()), 2, ToScalar(kStepErrorBgr),
               cv::FILLED);
  }
  DrawAxes(compensation, &plot);
  return plot;
}

absl::Status WriteCompensationPng(const v1::Compensation& compensation, const std::string& path) {
  absl::StatusOr<CompensationPlot> plot = RenderCompensationPlot(compensation);
  if (!plot.ok()) return plot.status();
  return WritePngFile(plot->image, path);
}

}  // namespace locus::client
