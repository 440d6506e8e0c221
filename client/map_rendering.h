#ifndef LOCUS_CLIENT_MAP_RENDERING_H_
#define LOCUS_CLIENT_MAP_RENDERING_H_

// Pictures and summaries of elevation maps for people: a PNG with a legend
// and a JSON description of the map's geometry, labels and statistics.

#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/elevation_map.h"
#include "locus/v1/elevation_map.pb.h"
#include "opencv2/core.hpp"
#include "opencv2/imgproc.hpp"

namespace locus::client {

// Flat colours (BGR) of the cells that have no elevation. Neither appears
// in the elevation colour maps (TURBO, VIRIDIS).
inline const cv::Vec3b kUnknownBgr(0, 0, 0);            // black
inline const cv::Vec3b kOccludedBgr(128, 128, 128);     // grey ...
inline const cv::Vec3b kOccludedHatchBgr(255, 0, 255);  // ... hatched in magenta
inline const cv::Vec3b kBackgroundBgr(255, 255, 255);   // around the map and legend

struct RenderOptions {
  // Each cell is drawn as a square of cell_px pixels: at least
  // min_cell_px, and enough for the map's longer side to reach min_map_px,
  // unless that would exceed max_map_px (then as large as fits, >= 1).
  int min_cell_px = 4;
  int min_map_px = 512;
  int max_map_px = 4096;
  int colormap = cv::COLORMAP_TURBO;  // a cv::ColormapTypes value
  std::string title;                  // first line of the legend; empty: none
};

// Where things are in a rendered image.
struct RenderedMap {
  cv::Mat image;  // CV_8UC3, BGR
  int cell_px = 0;
  int map_rows = 0;
  cv::Rect map_area;             // the cells; +x right, +y up (map row 0 at the bottom)
  cv::Rect legend_area;          // the colour bar, its labels and the label swatches
  float min_elevation_m = 0.0f;  // the colour bar's range: KNOWN cells' extremes
  float max_elevation_m = 0.0f;
  bool has_known = false;

  // Image pixel at the centre of map cell (row, col).
  cv::Point CellCenterPixel(int row, int col) const;
};

// Draws KNOWN cells in `options.colormap` scaled to the KNOWN elevations'
// min..max, UNKNOWN cells black and OCCLUDED cells grey hatched in magenta;
// below the map, a legend: the colour bar with its min/max in metres and
// swatches labelled UNKNOWN and OCCLUDED. INVALID_ARGUMENT for an empty map
// or layers whose sizes differ from rows * cols.
absl::StatusOr<RenderedMap> RenderElevationMap(const core::ElevationMap& map,
                                               const RenderOptions& options = {});

// Renders and writes a PNG. FAILED_PRECONDITION naming `path` when it
// cannot be written.
absl::Status WriteElevationMapPng(const core::ElevationMap& map, const std::string& path,
                                  const RenderOptions& options = {});

// A JSON object: rows, cols, resolution_m, origin_m, extent_m,
// reference_frame (the enum name), map_in_world (translation_m, rotation
// w/x/y/z), label_counts (recounted from the label layer), statistics (the
// server's MapStatistics) and summaries (min/max/mean) of the KNOWN
// elevations and stddevs and of the OCCLUDED upper bounds; null where there
// is no such cell. The layers themselves are not included.
std::string ElevationMapToJson(const core::ElevationMap& map, v1::ReferenceFrame reference_frame);

// Writes ElevationMapToJson to `path`; FAILED_PRECONDITION naming it when
// it cannot be written.
absl::Status WriteElevationMapJson(const core::ElevationMap& map,
                                   v1::ReferenceFrame reference_frame, const std::string& path);

// `text` as a JSON string literal, quotes included.
std::string JsonString(std::string_view text);

}  // namespace locus::client

#endif  // LOCUS_CLIENT_MAP_RENDERING_H_
