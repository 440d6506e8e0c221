#ifndef LOCUS_CLIENT_MAP_RENDERING_H_
#define LOCUS_CLIENT_MAP_RENDERING_H_

// Pictures of elevation maps for people: the map with hill shading, axes in
// metres, the region asked for and the robot; below it a caption, a colour
// bar in metres, the label swatches and a scale bar.

#include <optional>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/elevation_map.h"
#include "opencv2/core.hpp"
#include "opencv2/imgproc.hpp"

namespace locus::client {

// Flat colours (BGR) of the cells that have no elevation. None appears in
// the elevation colour maps (TURBO, VIRIDIS); the OCCLUDED grey runs from
// kOccludedLowBgr (lowest upper bound) to kOccludedHighBgr, under magenta
// hatching.
inline const cv::Vec3b kUnknownBgr(0, 0, 0);             // black
inline const cv::Vec3b kOccludedLowBgr(72, 72, 72);      // dark grey ...
inline const cv::Vec3b kOccludedHighBgr(184, 184, 184);  // ... to light grey
inline const cv::Vec3b kOccludedHatchBgr(255, 0, 255);   // ... hatched in magenta
inline const cv::Vec3b kBackgroundBgr(255, 255, 255);    // around the map and legend
// The region asked for, a light line with a dark core so it shows on any
// colour; the robot, a light triangle outlined dark.
inline const cv::Vec3b kOutlineDarkBgr(0, 0, 0);
inline const cv::Vec3b kOutlineLightBgr(255, 255, 255);

// A pose in the map frame's x-y plane.
struct MapPose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;  // heading, counter-clockwise from +x
};

struct RenderOptions {
  // Each cell is drawn as a square of cell_px pixels: at least
  // min_cell_px, and enough for the map's longer side to reach min_map_px,
  // unless that would exceed max_map_px (then as large as fits, >= 1).
  int min_cell_px = 4;
  int min_map_px = 512;
  int max_map_px = 4096;
  int colormap = cv::COLORMAP_TURBO;  // a cv::ColormapTypes value
  std::string title;                  // the caption, wrapped to the width; empty: none
  // The colour scale; unset: the KNOWN elevations' min / max. A fixed range
  // keeps one colour per elevation across maps (a watch); values beyond it
  // take the end colours.
  std::optional<float> min_elevation_m;
  std::optional<float> max_elevation_m;
  // Shades KNOWN cells as lit from the north-west (up-left), so relief shows
  // beside the colour; flat ground keeps its colour-bar colour exactly.
  bool hill_shading = true;
  // Drawn over the map when given, in map-frame metres.
  std::vector<Eigen::Vector2d> region_m;
  std::optional<MapPose2> robot;
};

// A labelled tick: its value and where it is drawn along its axis (image x
// for the x axis and the colour bar, image y for the y axis).
struct Tick {
  double value = 0.0;
  int pixel = 0;
};

// Where things are in a rendered image.
struct RenderedMap {
  cv::Mat image;  // CV_8UC3, BGR
  int cell_px = 0;
  int map_rows = 0;
  cv::Rect map_area;             // the cells; +x right, +y up (map row 0 at the bottom)
  cv::Rect legend_area;          // caption, colour bar, swatches, scale bar
  cv::Rect caption_area;         // inside legend_area; empty without a title
  cv::Rect colour_bar;           // the bar itself
  float min_elevation_m = 0.0f;  // the colour bar's range
  float max_elevation_m = 0.0f;
  bool has_known = false;
  std::vector<Tick> x_ticks;    // below the map, map-frame x in metres
  std::vector<Tick> y_ticks;    // left of the map, map-frame y in metres
  std::vector<Tick> bar_ticks;  // under the colour bar, elevation in metres
  double scale_bar_m = 0.0;     // the scale bar's length ...
  cv::Rect scale_bar;           // ... and where it is

  // Image pixel at the centre of map cell (row, col).
  cv::Point CellCenterPixel(int row, int col) const;
  // Image pixel of a map-frame point (rounded; may lie outside map_area).
  cv::Point MapPointPixel(const core::GridGeometry& grid, const Eigen::Vector2d& point_m) const;
};

// Draws KNOWN cells in `options.colormap` over the colour scale (hill
// shaded), UNKNOWN cells black and OCCLUDED cells grey by their upper bound
// on the same scale, hatched in magenta; ticks in metres along the map's
// bottom and left edges; the region and the robot when given; then the
// legend. INVALID_ARGUMENT for an empty map, layers whose sizes differ from
// rows * cols, or a fixed range that is not finite with min < max.
absl::StatusOr<RenderedMap> RenderElevationMap(const core::ElevationMap& map,
                                               const RenderOptions& options = {});

// The colour of each cell as RenderElevationMap paints it, before the
// hatching: rows x cols, CV_8UC3, image row 0 the map's last row (+y up).
absl::StatusOr<cv::Mat> RenderCellColours(const core::ElevationMap& map,
                                          const RenderOptions& options = {});

// Renders and writes a PNG. FAILED_PRECONDITION naming `path` when it
// cannot be written.
absl::Status WriteElevationMapPng(const core::ElevationMap& map, const std::string& path,
                                  const RenderOptions& options = {});

}  // namespace locus::client

#endif  // LOCUS_CLIENT_MAP_RENDERING_H_
