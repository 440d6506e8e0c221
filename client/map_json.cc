#include "client/map_json.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "client/file_output.h"
#include "client/json_string.h"

namespace locus::client {
namespace {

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
                  ", \"images_skipped\": ", map.stats.images_skipped,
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
  return WriteFileBytes(path, json.data(), json.size());
}

}  // namespace locus::client
