#include "client/map_rendering.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "absl/strings/str_cat.h"
#include "client/file_output.h"
#include "client/internal/map_annotation.h"

namespace locus::client {
namespace {

using internal::kAxisBandPx;
using internal::kAxisLabelPx;
using internal::kTextLinePx;
using internal::PutText;
using internal::TextWidth;
using internal::ToScalar;

constexpr int kMarginPx = 10;
constexpr int kLegendMinWidthPx = 480;
constexpr int kBarHeightPx = 18;
constexpr int kBarTicksPx = 22;
constexpr int kSwatchRowHeightPx = 26;
constexpr int kScaleRowHeightPx = 22;
constexpr int kSwatchPx = 16;
constexpr int kHatchPeriodPx = 6;
constexpr int kHatchWidthPx = 2;
const cv::Scalar kFrameColor(96, 96, 96);
// Light from the north-west (up-left in the picture), 45 degrees high.
const Eigen::Vector3d kLightDirection = Eigen::Vector3d(-1.0, 1.0, std::sqrt(2.0)).normalized();

bool IsHatchPixel(int x, int y) { return (x + y) % kHatchPeriodPx < kHatchWidthPx; }

// 256 colours of the colour map, index 0 = lowest elevation.
std::vector<cv::Vec3b> ColormapLut(int colormap) {
  cv::Mat ramp(256, 1, CV_8UC1);
  for (int i = 0; i < 256; ++i) ramp.at<uint8_t>(i, 0) = static_cast<uint8_t>(i);
  cv::Mat colours;
  cv::applyColorMap(ramp, colours, colormap);
  std::vector<cv::Vec3b> lut(256);
  for (int i = 0; i < 256; ++i) lut[i] = colours.at<cv::Vec3b>(i, 0);
  return lut;
}

double ScaleFraction(float z, float min_z, float max_z) {
  if (!(max_z > min_z)) return 0.5;
  return std::clamp((static_cast<double>(z) - min_z) / (static_cast<double>(max_z) - min_z), 0.0,
                    1.0);
}

int LutIndex(float z, float min_z, float max_z) {
  return static_cast<int>(std::lround(ScaleFraction(z, min_z, max_z) * 255.0));
}

cv::Vec3b OccludedGrey(float upper_bound_m, float min_z, float max_z) {
  const double t = std::isfinite(upper_bound_m) ? ScaleFraction(upper_bound_m, min_z, max_z) : 0.0;
  const auto grey = static_cast<uint8_t>(
      std::lround(kOccludedLowBgr[0] + t * (kOccludedHighBgr[0] - kOccludedLowBgr[0])));
  return cv::Vec3b(grey, grey, grey);
}

absl::Status CheckLayers(const core::ElevationMap& map) {
  if (map.grid.rows <= 0 || map.grid.cols <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("map: empty grid (", map.grid.rows, " x ", map.grid.cols, " cells)"));
  }
  const std::size_t cells = map.grid.size();
  if (map.label.size() != cells || map.elevation_m.size() != cells ||
      map.upper_bound_m.size() != cells || map.stddev_m.size() != cells) {
    return absl::InvalidArgumentError(
        absl::StrCat("map: layer sizes differ from rows * cols = ", cells));
  }
  return absl::OkStatus();
}

// The colour scale: the fixed range, else the KNOWN cells' extremes.
absl::Status SetColourScale(const core::ElevationMap& map, const RenderOptions& options,
                            RenderedMap& out) {
  float min_z = std::numeric_limits<float>::infinity();
  float max_z = -std::numeric_limits<float>::infinity();
  for (std::size_t i = 0; i < map.grid.size(); ++i) {
    if (map.LabelAt(i) == core::CellLabel::kKnown && std::isfinite(map.elevation_m[i])) {
      min_z = std::min(min_z, map.elevation_m[i]);
      max_z = std::max(max_z, map.elevation_m[i]);
    }
  }
  out.has_known = min_z <= max_z;
  out.min_elevation_m = options.min_elevation_m.value_or(out.has_known ? min_z : 0.0f);
  out.max_elevation_m = options.max_elevation_m.value_or(out.has_known ? max_z : 0.0f);
  const bool fixed = options.min_elevation_m.has_value() || options.max_elevation_m.has_value();
  if (fixed && !(std::isfinite(out.min_elevation_m) && std::isfinite(out.max_elevation_m) &&
                 out.min_elevation_m < out.max_elevation_m)) {
    return absl::InvalidArgumentError(absl::StrCat("colour range: need finite min < max, got ",
                                                   out.min_elevation_m, " .. ",
                                                   out.max_elevation_m));
  }
  return absl::OkStatus();
}

int CellSizePx(const core::GridGeometry& grid, const RenderOptions& options) {
  const int longer = std::max(grid.rows, grid.cols);
  int cell_px = std::max({options.min_cell_px, (options.min_map_px + longer - 1) / longer, 1});
  if (static_cast<int64_t>(longer) * cell_px > options.max_map_px) {
    cell_px = std::max(1, options.max_map_px / longer);
  }
  return cell_px;
}

// The elevation of a KNOWN neighbour, or NaN.
float KnownElevation(const core::ElevationMap& map, int row, int col) {
  if (row < 0 || col < 0 || row >= map.grid.rows || col >= map.grid.cols) return NAN;
  const std::size_t i = map.grid.Index(row, col);
  return map.LabelAt(i) == core::CellLabel::kKnown ? map.elevation_m[i] : NAN;
}

// Slope of the KNOWN surface through a cell along one axis (centred where
// both neighbours are KNOWN, one-sided otherwise, 0 with neither).
double Slope(const core::ElevationMap& map, int row, int col, int d_row, int d_col) {
  const float here = map.elevation_m[map.grid.Index(row, col)];
  const float ahead = KnownElevation(map, row + d_row, col + d_col);
  const float behind = KnownElevation(map, row - d_row, col - d_col);
  const double res = map.grid.resolution_m;
  if (std::isfinite(ahead) && std::isfinite(behind)) return (ahead - behind) / (2.0 * res);
  if (std::isfinite(ahead)) return (ahead - here) / res;
  if (std::isfinite(behind)) return (here - behind) / res;
  return 0.0;
}

// Lambertian brightness relative to flat ground (flat: exactly 1).
double HillShade(const core::ElevationMap& map, int row, int col) {
  const Eigen::Vector3d normal =
      Eigen::Vector3d(-Slope(map, row, col, 0, 1), -Slope(map, row, col, 1, 0), 1.0).normalized();
  const double lit = std::max(0.0, normal.dot(kLightDirection)) / kLightDirection.z();
  return std::clamp(0.45 + 0.55 * lit, 0.35, 1.3);
}

cv::Vec3b Shaded(const cv::Vec3b& colour, double factor) {
  if (factor == 1.0) return colour;
  cv::Vec3b out;
  for (int k = 0; k < 3; ++k) {
    out[k] = static_cast<uint8_t>(std::clamp(std::lround(colour[k] * factor), 0L, 255L));
  }
  return out;
}

// One pixel per cell, +y up (`occluded` marks the OCCLUDED ones).
cv::Mat CellColourImage(const core::ElevationMap& map, const RenderOptions& options,
                        const std::vector<cv::Vec3b>& lut, const RenderedMap& out,
                        cv::Mat& occluded) {
  const int rows = map.grid.rows;
  const int cols = map.grid.cols;
  cv::Mat cells(rows, cols, CV_8UC3);
  occluded = cv::Mat(rows, cols, CV_8UC1, cv::Scalar(0));
  for (int r = 0; r < rows; ++r) {
    const int image_row = rows - 1 - r;
    for (int c = 0; c < cols; ++c) {
      const std::size_t i = map.grid.Index(r, c);
      cv::Vec3b colour = kUnknownBgr;
      switch (map.LabelAt(i)) {
        case core::CellLabel::kKnown:
          if (std::isfinite(map.elevation_m[i])) {
            colour = lut[LutIndex(map.elevation_m[i], out.min_elevation_m, out.max_elevation_m)];
            if (options.hill_shading) colour = Shaded(colour, HillShade(map, r, c));
          }
          break;
        case core::CellLabel::kOccluded:
          colour = OccludedGrey(map.upper_bound_m[i], out.min_elevation_m, out.max_elevation_m);
          occluded.at<uint8_t>(image_row, c) = 1;
          break;
        case core::CellLabel::kUnknown:
          break;
      }
      cells.at<cv::Vec3b>(image_row, c) = colour;
    }
  }
  return cells;
}

void DrawCells(const core::ElevationMap& map, const RenderOptions& options,
               const std::vector<cv::Vec3b>& lut, RenderedMap& out) {
  // One pixel per cell, then scaled by nearest neighbour and hatched.
  cv::Mat occluded;
  const cv::Mat cells = CellColourImage(map, options, lut, out, occluded);
  cv::Mat map_view = out.image(out.map_area);
  cv::resize(cells, map_view, map_view.size(), 0, 0, cv::INTER_NEAREST);
  cv::Mat occluded_px;
  cv::resize(occluded, occluded_px, map_view.size(), 0, 0, cv::INTER_NEAREST);
  for (int y = 0; y < map_view.rows; ++y) {
    const uint8_t* mask = occluded_px.ptr<uint8_t>(y);
    cv::Vec3b* pixel = map_view.ptr<cv::Vec3b>(y);
    for (int x = 0; x < map_view.cols; ++x) {
      if (mask[x] != 0 && IsHatchPixel(out.map_area.x + x, out.map_area.y + y)) {
        pixel[x] = kOccludedHatchBgr;
      }
    }
  }
  const cv::Rect& a = out.map_area;
  cv::rectangle(out.image, cv::Rect(a.x - 1, a.y - 1, a.width + 2, a.height + 2), kFrameColor, 1);
}

// The colour bar with round ticks in metres, under a line naming it.
int DrawColourBar(const std::vector<cv::Vec3b>& lut, int x0, int y, int width, RenderedMap& out) {
  PutText(out.image, "elevation of KNOWN cells, m", cv::Point(x0, y + 13));
  y += kTextLinePx;
  out.colour_bar = cv::Rect(x0 + 1, y, width - 2, kBarHeightPx);
  const cv::Rect& bar = out.colour_bar;
  const bool scaled = out.max_elevation_m > out.min_elevation_m;
  if (out.has_known || scaled) {
    for (int x = 0; x < bar.width; ++x) {
      const int index = (x * 255 + (bar.width - 1) / 2) / (bar.width - 1);
      cv::line(out.image, cv::Point(bar.x + x, bar.y), cv::Point(bar.x + x, bar.y + bar.height - 1),
               ToScalar(lut[index]), 1);
    }
  } else {
    out.image(bar).setTo(cv::Scalar(224, 224, 224));
    PutText(out.image, "no KNOWN cells", cv::Point(x0 + 6, y + 13));
  }
  // The frame goes around the bar, not over its end colours.
  cv::rectangle(out.image, cv::Rect(bar.x - 1, bar.y - 1, bar.width + 2, bar.height + 2),
                kFrameColor, 1);
  y += kBarHeightPx;
  if (scaled) {
    const double span = out.max_elevation_m - out.min_elevation_m;
    const double px_per_m = (bar.width - 1) / span;
    const std::vector<double> ticks =
        internal::NiceTicks(out.min_elevation_m, out.max_elevation_m, px_per_m, 60);
    const double spacing = ticks.size() > 1 ? ticks[1] - ticks[0] : span;
    for (const double z : ticks) {
      const int px = bar.x + static_cast<int>(std::lround((z - out.min_elevation_m) * px_per_m));
      cv::line(out.image, cv::Point(px, y + 1), cv::Point(px, y + internal::kTickLengthPx),
               ToScalar(kOutlineDarkBgr), 1);
      const std::string label = internal::TickText(z, spacing);
      const int left = std::clamp(px - TextWidth(label) / 2, x0, x0 + width - TextWidth(label));
      PutText(out.image, label, cv::Point(left, y + internal::kTickLengthPx + 14));
      out.bar_ticks.push_back({z, px});
    }
  }
  return y + kBarTicksPx;
}

int DrawSwatches(int x0, int y, RenderedMap& out) {
  const cv::Rect unknown_swatch(x0, y + 5, kSwatchPx, kSwatchPx);
  out.image(unknown_swatch).setTo(ToScalar(kUnknownBgr));
  cv::rectangle(out.image, unknown_swatch, kFrameColor, 1);
  PutText(out.image, "UNKNOWN", cv::Point(unknown_swatch.x + kSwatchPx + 6, y + 18));
  // OCCLUDED: its grey ramp, low to high upper bound, hatched.
  const cv::Rect occluded_swatch(x0 + 110, y + 5, 3 * kSwatchPx, kSwatchPx);
  for (int x = occluded_swatch.x; x < occluded_swatch.br().x; ++x) {
    const float t = static_cast<float>(x - occluded_swatch.x) / (occluded_swatch.width - 1);
    const cv::Vec3b grey = OccludedGrey(t, 0.0f, 1.0f);
    for (int yy = occluded_swatch.y; yy < occluded_swatch.br().y; ++yy) {
      out.image.at<cv::Vec3b>(yy, x) = IsHatchPixel(x, yy) ? kOccludedHatchBgr : grey;
    }
  }
  cv::rectangle(out.image, occluded_swatch, kFrameColor, 1);
  PutText(out.image, "OCCLUDED (grey: its upper bound)",
          cv::Point(occluded_swatch.br().x + 6, y + 18));
  return y + kSwatchRowHeightPx;
}

}  // namespace

cv::Point RenderedMap::CellCenterPixel(int row, int col) const {
  return cv::Point(map_area.x + col * cell_px + cell_px / 2,
                   map_area.y + (map_rows - 1 - row) * cell_px + cell_px / 2);
}

cv::Point RenderedMap::MapPointPixel(const core::GridGeometry& grid,
                                     const Eigen::Vector2d& point_m) const {
  const double px_per_m = cell_px / grid.resolution_m;
  return cv::Point(
      map_area.x + static_cast<int>(std::lround((point_m.x() - grid.origin_m.x()) * px_per_m)),
      map_area.y + map_area.height -
          static_cast<int>(std::lround((point_m.y() - grid.origin_m.y()) * px_per_m)));
}

absl::StatusOr<cv::Mat> RenderCellColours(const core::ElevationMap& map,
                                          const RenderOptions& options) {
  if (absl::Status status = CheckLayers(map); !status.ok()) return status;
  RenderedMap scale;
  if (absl::Status status = SetColourScale(map, options, scale); !status.ok()) return status;
  cv::Mat occluded;
  return CellColourImage(map, options, ColormapLut(options.colormap), scale, occluded);
}

absl::StatusOr<RenderedMap> RenderElevationMap(const core::ElevationMap& map,
                                               const RenderOptions& options) {
  if (absl::Status status = CheckLayers(map); !status.ok()) return status;
  RenderedMap out;
  out.map_rows = map.grid.rows;
  if (absl::Status status = SetColourScale(map, options, out); !status.ok()) return status;
  out.cell_px = CellSizePx(map.grid, options);

  // Layout: the y labels and the map (centred), the x labels, the legend.
  const int map_w = map.grid.cols * out.cell_px;
  const int map_h = map.grid.rows * out.cell_px;
  const int content_w = std::max(kAxisLabelPx + map_w, kLegendMinWidthPx);
  const std::vector<std::string> caption = options.title.empty()
                                               ? std::vector<std::string>{}
                                               : internal::WrapText(options.title, content_w);
  const int caption_h = static_cast<int>(caption.size()) * kTextLinePx;
  const int legend_h =
      caption_h + kTextLinePx + kBarHeightPx + kBarTicksPx + kSwatchRowHeightPx + kScaleRowHeightPx;
  const int width = content_w + 2 * kMarginPx;
  const int height = kMarginPx + map_h + kAxisBandPx + kMarginPx + legend_h + kMarginPx;
  out.image = cv::Mat(height, width, CV_8UC3, ToScalar(kBackgroundBgr));
  out.map_area = cv::Rect(kMarginPx + kAxisLabelPx + (content_w - kAxisLabelPx - map_w) / 2,
                          kMarginPx, map_w, map_h);
  out.legend_area =
      cv::Rect(kMarginPx, kMarginPx + map_h + kAxisBandPx + kMarginPx, content_w, legend_h);

  const std::vector<cv::Vec3b> lut = ColormapLut(options.colormap);
  DrawCells(map, options, lut, out);
  internal::DrawAxes(map.grid, out);
  internal::DrawRegion(map.grid, options.region_m, out);
  if (options.robot.has_value()) internal::DrawRobot(map.grid, *options.robot, out);

  const int x0 = out.legend_area.x;
  int y = out.legend_area.y;
  if (!caption.empty()) out.caption_area = cv::Rect(x0, y, content_w, caption_h);
  for (const std::string& line : caption) {
    PutText(out.image, line, cv::Point(x0, y + 13));
    y += kTextLinePx;
  }
  y = DrawColourBar(lut, x0, y, std::min(content_w, 400), out);
  y = DrawSwatches(x0, y, out);
  internal::DrawScaleBar(map.grid, cv::Point(x0 + 1, y + 6), out);
  const std::string axes = "+x right, +y up, metres";
  PutText(out.image, axes, cv::Point(x0 + content_w - TextWidth(axes), y + 13));
  return out;
}

absl::Status WriteElevationMapPng(const core::ElevationMap& map, const std::string& path,
                                  const RenderOptions& options) {
  absl::StatusOr<RenderedMap> rendered = RenderElevationMap(map, options);
  if (!rendered.ok()) return rendered.status();
  return WritePngFile(rendered->image, path);
}

}  // namespace locus::client
