#include "client/internal/map_annotation.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "opencv2/imgproc.hpp"

namespace locus::client::internal {
namespace {

const cv::Scalar kTextColor(0, 0, 0);
constexpr int kMinXTickSpacingPx = 64;
constexpr int kMinYTickSpacingPx = 36;
constexpr int kMinScaleBarPx = 60;
constexpr int kScaleBarHeightPx = 6;
constexpr int kRobotNosePx = 13;
constexpr int kRobotTailPx = 9;

// The smallest of 1, 2, 5 times a power of ten that is at least `least`.
double NiceStepAtLeast(double least) {
  const double decade = std::pow(10.0, std::floor(std::log10(least)));
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * decade >= least * (1.0 - 1e-9)) return m * decade;
  }
  return 10.0 * decade;
}

double PixelsPerMetre(const core::GridGeometry& grid, const RenderedMap& out) {
  return out.cell_px / grid.resolution_m;
}

}  // namespace

void PutText(cv::Mat& image, const std::string& text, cv::Point baseline_left) {
  cv::putText(image, text, baseline_left, kFont, kFontScale, kTextColor, 1, cv::LINE_AA);
}

int TextWidth(const std::string& text) {
  int baseline = 0;
  return cv::getTextSize(text, kFont, kFontScale, 1, &baseline).width;
}

std::vector<std::string> WrapText(const std::string& text, int width_px) {
  std::vector<std::string> lines;
  std::string line;
  for (absl::string_view word_view : absl::StrSplit(text, ' ', absl::SkipEmpty())) {
    std::string word(word_view);
    const std::string joined = line.empty() ? word : absl::StrCat(line, " ", word);
    if (TextWidth(joined) <= width_px) {
      line = joined;
      continue;
    }
    if (!line.empty()) lines.push_back(line);
    // A word wider than the line alone: cut it where it stops fitting.
    while (TextWidth(word) > width_px && word.size() > 1) {
      std::size_t fits = 1;
      while (fits + 1 < word.size() && TextWidth(word.substr(0, fits + 1)) <= width_px) ++fits;
      lines.push_back(word.substr(0, fits));
      word = word.substr(fits);
    }
    line = word;
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

std::vector<double> NiceTicks(double lo, double hi, double px_per_unit, int min_spacing_px) {
  std::vector<double> ticks;
  if (!(hi >= lo) || !(px_per_unit > 0.0)) return ticks;
  const double step = NiceStepAtLeast(min_spacing_px / px_per_unit);
  const double tolerance = 1e-9 * std::max({1.0, std::abs(lo), std::abs(hi)});
  for (double k = std::ceil((lo - tolerance) / step); k * step <= hi + tolerance; k += 1.0) {
    const double value = k * step;
    ticks.push_back(value == 0.0 ? 0.0 : value);  // no "-0"
  }
  return ticks;
}

std::string TickText(double value, double spacing) {
  const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(spacing) + 1e-9)));
  const double shown = std::abs(value) < 0.5 * spacing ? 0.0 : value;
  return absl::StrFormat("%.*f", decimals, shown);
}

void DrawAxes(const core::GridGeometry& grid, RenderedMap& out) {
  const double px_per_m = PixelsPerMetre(grid, out);
  const cv::Rect& area = out.map_area;
  const cv::Scalar dark = ToScalar(kOutlineDarkBgr);

  const std::vector<double> xs =
      NiceTicks(grid.origin_m.x(), grid.origin_m.x() + grid.cols * grid.resolution_m, px_per_m,
                kMinXTickSpacingPx);
  const double x_spacing = xs.size() > 1 ? xs[1] - xs[0] : grid.resolution_m;
  const int bottom = area.y + area.height;
  for (const double x : xs) {
    const int px = out.MapPointPixel(grid, Eigen::Vector2d(x, grid.origin_m.y())).x;
    cv::line(out.image, cv::Point(px, bottom + 1), cv::Point(px, bottom + kTickLengthPx), dark, 1);
    const std::string label = TickText(x, x_spacing);
    PutText(out.image, label, cv::Point(px - TextWidth(label) / 2, bottom + kTickLengthPx + 14));
    out.x_ticks.push_back({x, px});
  }

  const std::vector<double> ys =
      NiceTicks(grid.origin_m.y(), grid.origin_m.y() + grid.rows * grid.resolution_m, px_per_m,
                kMinYTickSpacingPx);
  const double y_spacing = ys.size() > 1 ? ys[1] - ys[0] : grid.resolution_m;
  for (const double y : ys) {
    const int py = out.MapPointPixel(grid, Eigen::Vector2d(grid.origin_m.x(), y)).y;
    cv::line(out.image, cv::Point(area.x - kTickLengthPx, py), cv::Point(area.x - 2, py), dark, 1);
    const std::string label = TickText(y, y_spacing);
    PutText(out.image, label, cv::Point(area.x - kTickLengthPx - 3 - TextWidth(label), py + 4));
    out.y_ticks.push_back({y, py});
  }
}

void DrawRegion(const core::GridGeometry& grid, const std::vector<Eigen::Vector2d>& region_m,
                RenderedMap& out) {
  if (region_m.size() < 2) return;
  std::vector<cv::Point> pixels;
  pixels.reserve(region_m.size());
  for (const Eigen::Vector2d& vertex : region_m) pixels.push_back(out.MapPointPixel(grid, vertex));
  cv::polylines(out.image, pixels, /*isClosed=*/true, ToScalar(kOutlineLightBgr), 3, cv::LINE_8);
  cv::polylines(out.image, pixels, true, ToScalar(kOutlineDarkBgr), 1, cv::LINE_8);
}

void DrawRobot(const core::GridGeometry& grid, const MapPose2& robot, RenderedMap& out) {
  const cv::Point centre = out.MapPointPixel(grid, Eigen::Vector2d(robot.x_m, robot.y_m));
  // Image y points down: a heading yaw is the image direction (cos, -sin).
  auto along = [&](double angle_rad, int length_px) {
    return cv::Point(centre.x + static_cast<int>(std::lround(length_px * std::cos(angle_rad))),
                     centre.y - static_cast<int>(std::lround(length_px * std::sin(angle_rad))));
  };
  const double back_rad = 140.0 * M_PI / 180.0;
  const std::vector<cv::Point> triangle = {along(robot.yaw_rad, kRobotNosePx),
                                           along(robot.yaw_rad + back_rad, kRobotTailPx),
                                           along(robot.yaw_rad - back_rad, kRobotTailPx)};
  cv::fillConvexPoly(out.image, triangle, ToScalar(kOutlineLightBgr), cv::LINE_8);
  cv::polylines(out.image, triangle, true, ToScalar(kOutlineDarkBgr), 1, cv::LINE_8);
}

void DrawScaleBar(const core::GridGeometry& grid, cv::Point left, RenderedMap& out) {
  const double px_per_m = PixelsPerMetre(grid, out);
  out.scale_bar_m = NiceStepAtLeast(kMinScaleBarPx / px_per_m);
  const int length_px = static_cast<int>(std::lround(out.scale_bar_m * px_per_m));
  out.scale_bar = cv::Rect(left.x, left.y, length_px, kScaleBarHeightPx);
  out.image(out.scale_bar).setTo(ToScalar(kOutlineDarkBgr));
  const double spacing = out.scale_bar_m;
  PutText(out.image, TickText(out.scale_bar_m, spacing) + " m",
          cv::Point(left.x + length_px + 6, left.y + kScaleBarHeightPx + 1));
}

}  // namespace locus::client::internal
