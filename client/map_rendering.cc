#include "client/map_rendering.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "opencv2/imgcodecs.hpp"

namespace locus::client {
namespace {

constexpr int kMarginPx = 10;
constexpr int kLegendMinWidthPx = 480;
constexpr int kTitleHeightPx = 22;
constexpr int kBarHeightPx = 18;
constexpr int kBarLabelHeightPx = 22;
constexpr int kSwatchRowHeightPx = 26;
constexpr int kSwatchPx = 16;
constexpr int kHatchPeriodPx = 6;
constexpr int kHatchWidthPx = 2;
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kFontScale = 0.45;
const cv::Scalar kTextColor(0, 0, 0);
const cv::Scalar kFrameColor(96, 96, 96);

cv::Scalar ToScalar(const cv::Vec3b& bgr) { return cv::Scalar(bgr[0], bgr[1], bgr[2]); }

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

int LutIndex(float z, float min_z, float max_z) {
  if (!(max_z > min_z)) return 128;
  const double t = (static_cast<double>(z) - min_z) / (static_cast<double>(max_z) - min_z);
  return std::clamp(static_cast<int>(std::lround(t * 255.0)), 0, 255);
}

void PutText(cv::Mat& image, const std::string& text, cv::Point baseline_left) {
  cv::putText(image, text, baseline_left, kFont, kFontScale, kTextColor, 1, cv::LINE_AA);
}

int TextWidth(const std::string& text) {
  int baseline = 0;
  return cv::getTextSize(text, kFont, kFontScale, 1, &baseline).width;
}

void FillHatched(cv::Mat& image, const cv::Rect& rect) {
  for (int y = rect.y; y < rect.y + rect.height; ++y) {
    for (int x = rect.x; x < rect.x + rect.width; ++x) {
      image.at<cv::Vec3b>(y, x) = IsHatchPixel(x, y) ? kOccludedHatchBgr : kOccludedBgr;
    }
  }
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

absl::Status WriteBytes(const std::string& path, const char* data, std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return absl::FailedPreconditionError(absl::StrCat("cannot open \"", path, "\""));
  out.write(data, static_cast<std::streamsize>(size));
  out.close();
  if (!out) return absl::FailedPreconditionError(absl::StrCat("cannot write \"", path, "\""));
  return absl::OkStatus();
}

// Doubles (geometry) with 12 significant digits; float layer values with 7,
// their own precision, so 0.9f prints as 0.9.
std::string JsonNumber(double value) {
  if (!std::isfinite(value)) return "null";
  return absl::StrFormat("%.12g", value);
}
std::string JsonFloat(double value) {
  if (!std::isfinite(value)) return "null";
  return absl::StrFormat("%.7g", value);
}

// min / max / mean of the values of cells with `label`; nulls when none.
std::string JsonSummary(const core::ElevationMap& map, const std::vector<float>& layer,
                        core::CellLabel label) {
  double min = std::numeric_limits<double>::infinity();
  double max = -std::numeric_limits<double>::infinity();
  double sum = 0.0;
  int64_t count = 0;
  for (std::size_t i = 0; i < layer.size() && i < map.label.size(); ++i) {
    if (map.LabelAt(i) != label || !std::isfinite(layer[i])) continue;
    min = std::min<double>(min, layer[i]);
    max = std::max<double>(max, layer[i]);
    sum += layer[i];
    ++count;
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  return absl::StrCat("{\"min\": ", JsonFloat(count > 0 ? min : nan),
                      ", \"max\": ", JsonFloat(count > 0 ? max : nan),
                      ", \"mean\": ", JsonFloat(count > 0 ? sum / count : nan),
                      ", \"cells\": ", count, "}");
}

}  // namespace

cv::Point RenderedMap::CellCenterPixel(int row, int col) const {
  return cv::Point(map_area.x + col * cell_px + cell_px / 2,
                   map_area.y + (map_rows - 1 - row) * cell_px + cell_px / 2);
}

absl::StatusOr<RenderedMap> RenderElevationMap(const core::ElevationMap& map,
                                               const RenderOptions& options) {
  if (absl::Status status = CheckLayers(map); !status.ok()) return status;
  const int rows = map.grid.rows;
  const int cols = map.grid.cols;

  RenderedMap out;
  out.map_rows = rows;
  // Colour scale: the KNOWN cells' extremes.
  float min_z = std::numeric_limits<float>::infinity();
  float max_z = -std::numeric_limits<float>::infinity();
  for (std::size_t i = 0; i < map.grid.size(); ++i) {
    if (map.LabelAt(i) == core::CellLabel::kKnown && std::isfinite(map.elevation_m[i])) {
      min_z = std::min(min_z, map.elevation_m[i]);
      max_z = std::max(max_z, map.elevation_m[i]);
    }
  }
  out.has_known = min_z <= max_z;
  out.min_elevation_m = out.has_known ? min_z : 0.0f;
  out.max_elevation_m = out.has_known ? max_z : 0.0f;

  // Cell size.
  const int longer = std::max(rows, cols);
  int cell_px = std::max(options.min_cell_px, (options.min_map_px + longer - 1) / longer);
  cell_px = std::max(cell_px, 1);
  if (static_cast<int64_t>(longer) * cell_px > options.max_map_px) {
    cell_px = std::max(1, options.max_map_px / longer);
  }
  out.cell_px = cell_px;

  // Layout: the map (centred), then the legend below it.
  const int map_w = cols * cell_px;
  const int map_h = rows * cell_px;
  const int content_w = std::max(map_w, kLegendMinWidthPx);
  const int title_h = options.title.empty() ? 0 : kTitleHeightPx;
  const int legend_h = title_h + kBarHeightPx + kBarLabelHeightPx + kSwatchRowHeightPx;
  const int width = content_w + 2 * kMarginPx;
  const int height = kMarginPx + map_h + kMarginPx + legend_h + kMarginPx;
  out.image = cv::Mat(height, width, CV_8UC3, ToScalar(kBackgroundBgr));
  out.map_area = cv::Rect(kMarginPx + (content_w - map_w) / 2, kMarginPx, map_w, map_h);
  out.legend_area = cv::Rect(kMarginPx, kMarginPx + map_h + kMarginPx, content_w, legend_h);

  // One pixel per cell, +y up, then scaled by nearest neighbour.
  const std::vector<cv::Vec3b> lut = ColormapLut(options.colormap);
  cv::Mat cells(rows, cols, CV_8UC3);
  cv::Mat occluded(rows, cols, CV_8UC1, cv::Scalar(0));
  for (int r = 0; r < rows; ++r) {
    const int image_row = rows - 1 - r;
    for (int c = 0; c < cols; ++c) {
      const std::size_t i = map.grid.Index(r, c);
      cv::Vec3b colour = kUnknownBgr;
      switch (map.LabelAt(i)) {
        case core::CellLabel::kKnown:
          if (std::isfinite(map.elevation_m[i])) {
            colour = lut[LutIndex(map.elevation_m[i], min_z, max_z)];
          }
          break;
        case core::CellLabel::kOccluded:
          colour = kOccludedBgr;
          occluded.at<uint8_t>(image_row, c) = 1;
          break;
        case core::CellLabel::kUnknown:
          break;
      }
      cells.at<cv::Vec3b>(image_row, c) = colour;
    }
  }
  cv::Mat map_view = out.image(out.map_area);
  cv::resize(cells, map_view, map_view.size(), 0, 0, cv::INTER_NEAREST);
  cv::Mat occluded_px;
  cv::resize(occluded, occluded_px, map_view.size(), 0, 0, cv::INTER_NEAREST);
  for (int y = 0; y < map_h; ++y) {
    const uint8_t* mask = occluded_px.ptr<uint8_t>(y);
    cv::Vec3b* pixel = map_view.ptr<cv::Vec3b>(y);
    for (int x = 0; x < map_w; ++x) {
      if (mask[x] != 0 && IsHatchPixel(out.map_area.x + x, out.map_area.y + y)) {
        pixel[x] = kOccludedHatchBgr;
      }
    }
  }
  cv::rectangle(out.image, cv::Rect(out.map_area.x - 1, out.map_area.y - 1, map_w + 2, map_h + 2),
                kFrameColor, 1);

  // Legend.
  int y = out.legend_area.y;
  const int x0 = out.legend_area.x;
  if (!options.title.empty()) {
    PutText(out.image, options.title, cv::Point(x0, y + 15));
    y += kTitleHeightPx;
  }
  const int bar_w = std::min(content_w, 400);
  const cv::Rect bar(x0 + 1, y, bar_w - 2, kBarHeightPx);
  if (out.has_known) {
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
  const std::string min_text =
      out.has_known ? absl::StrFormat("%.3f m", out.min_elevation_m) : std::string("-");
  const std::string max_text =
      out.has_known ? absl::StrFormat("%.3f m", out.max_elevation_m) : std::string("-");
  const std::string bar_caption = "elevation (KNOWN)";
  PutText(out.image, min_text, cv::Point(x0, y + 16));
  PutText(out.image, max_text, cv::Point(x0 + bar_w - TextWidth(max_text), y + 16));
  PutText(out.image, bar_caption, cv::Point(x0 + (bar_w - TextWidth(bar_caption)) / 2, y + 16));
  y += kBarLabelHeightPx;

  const cv::Rect unknown_swatch(x0, y + 5, kSwatchPx, kSwatchPx);
  out.image(unknown_swatch).setTo(ToScalar(kUnknownBgr));
  cv::rectangle(out.image, unknown_swatch, kFrameColor, 1);
  PutText(out.image, "UNKNOWN", cv::Point(unknown_swatch.x + kSwatchPx + 6, y + 18));
  const cv::Rect occluded_swatch(x0 + 120, y + 5, kSwatchPx, kSwatchPx);
  FillHatched(out.image, occluded_swatch);
  cv::rectangle(out.image, occluded_swatch, kFrameColor, 1);
  PutText(out.image, "OCCLUDED", cv::Point(occluded_swatch.x + kSwatchPx + 6, y + 18));
  PutText(out.image, absl::StrFormat("+x right, +y up, cell %.3g m", map.grid.resolution_m),
          cv::Point(x0 + 250, y + 18));
  return out;
}

absl::Status WriteElevationMapPng(const core::ElevationMap& map, const std::string& path,
                                  const RenderOptions& options) {
  absl::StatusOr<RenderedMap> rendered = RenderElevationMap(map, options);
  if (!rendered.ok()) return rendered.status();
  std::vector<uint8_t> png;
  try {
    if (!cv::imencode(".png", rendered->image, png)) {
      return absl::InternalError("PNG encoding failed");
    }
  } catch (const cv::Exception& e) {
    return absl::InternalError(absl::StrCat("PNG encoding failed: ", e.what()));
  }
  return WriteBytes(path, reinterpret_cast<const char*>(png.data()), png.size());
}

std::string JsonString(std::string_view text) {
  std::string out = "\"";
  for (const char ch : text) {
    const unsigned char u = static_cast<unsigned char>(ch);
    switch (ch) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\b':
        out += "\\b";
        break;
      case '\f':
        out += "\\f";
        break;
      default:
        if (u < 0x20) {
          out += absl::StrFormat("\\u%04x", u);
        } else {
          out += ch;
        }
    }
  }
  out += "\"";
  return out;
}

std::string ElevationMapToJson(const core::ElevationMap& map, v1::ReferenceFrame reference_frame) {
  const core::GridGeometry& g = map.grid;
  int64_t unknown = 0;
  int64_t occluded = 0;
  int64_t known = 0;
  for (uint8_t l : map.label) {
    switch (static_cast<core::CellLabel>(l)) {
      case core::CellLabel::kUnknown:
        ++unknown;
        break;
      case core::CellLabel::kOccluded:
        ++occluded;
        break;
      case core::CellLabel::kKnown:
        ++known;
        break;
    }
  }
  const Eigen::Vector3d t = map.map_in_world.translation();
  const Eigen::Quaterniond q(map.map_in_world.rotation());
  std::string frame_name = v1::ReferenceFrame_Name(reference_frame);
  if (frame_name.empty()) frame_name = absl::StrCat(static_cast<int>(reference_frame));

  std::string json = "{\n";
  absl::StrAppend(&json, "  \"rows\": ", g.rows, ",\n");
  absl::StrAppend(&json, "  \"cols\": ", g.cols, ",\n");
  absl::StrAppend(&json, "  \"resolution_m\": ", JsonNumber(g.resolution_m), ",\n");
  absl::StrAppend(&json, "  \"origin_m\": {\"x\": ", JsonNumber(g.origin_m.x()),
                  ", \"y\": ", JsonNumber(g.origin_m.y()), "},\n");
  absl::StrAppend(&json, "  \"extent_m\": {\"min_x\": ", JsonNumber(g.origin_m.x()),
                  ", \"min_y\": ", JsonNumber(g.origin_m.y()),
                  ", \"max_x\": ", JsonNumber(g.origin_m.x() + g.cols * g.resolution_m),
                  ", \"max_y\": ", JsonNumber(g.origin_m.y() + g.rows * g.resolution_m), "},\n");
  absl::StrAppend(&json, "  \"layout\": ",
                  JsonString("row-major; row r along +y, col c along +x; "
                             "cell (0,0) at minimum x and y"),
                  ",\n");
  absl::StrAppend(&json, "  \"reference_frame\": ", JsonString(frame_name), ",\n");
  absl::StrAppend(&json, "  \"map_in_world\": {\"translation_m\": {\"x\": ", JsonNumber(t.x()),
                  ", \"y\": ", JsonNumber(t.y()), ", \"z\": ", JsonNumber(t.z()),
                  "}, \"rotation\": {\"w\": ", JsonNumber(q.w()), ", \"x\": ", JsonNumber(q.x()),
                  ", \"y\": ", JsonNumber(q.y()), ", \"z\": ", JsonNumber(q.z()), "}},\n");
  absl::StrAppend(&json, "  \"label_counts\": {\"unknown\": ", unknown,
                  ", \"occluded\": ", occluded, ", \"known\": ", known, "},\n");
  absl::StrAppend(&json, "  \"statistics\": {\"images_examined\": ", map.stats.images_examined,
                  ", \"subimages_used\": ", map.stats.subimages_used,
                  ", \"cells_unknown\": ", map.stats.cells_unknown,
                  ", \"cells_occluded\": ", map.stats.cells_occluded,
                  ", \"cells_known\": ", map.stats.cells_known,
                  ", \"compute_ms\": ", JsonNumber(map.stats.compute_ms), "},\n");
  absl::StrAppend(&json,
                  "  \"elevation_m\": ", JsonSummary(map, map.elevation_m, core::CellLabel::kKnown),
                  ",\n");
  absl::StrAppend(
      &json, "  \"stddev_m\": ", JsonSummary(map, map.stddev_m, core::CellLabel::kKnown), ",\n");
  absl::StrAppend(&json, "  \"upper_bound_m\": ",
                  JsonSummary(map, map.upper_bound_m, core::CellLabel::kOccluded), "\n");
  json += "}\n";
  return json;
}

absl::Status WriteElevationMapJson(const core::ElevationMap& map,
                                   v1::ReferenceFrame reference_frame, const std::string& path) {
  const std::string json = ElevationMapToJson(map, reference_frame);
  return WriteBytes(path, json.data(), json.size());
}

}  // namespace locus::client
