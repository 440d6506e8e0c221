#ifndef LOCUS_CLIENT_INTERNAL_MAP_ANNOTATION_H_
#define LOCUS_CLIENT_INTERNAL_MAP_ANNOTATION_H_

// What map_rendering draws around and over the cells: text, ticks, the
// region, the robot and the scale bar.

#include <string>
#include <vector>

#include "client/map_rendering.h"
#include "opencv2/core.hpp"

namespace locus::client::internal {

inline constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
inline constexpr double kFontScale = 0.45;
inline constexpr int kTextLinePx = 18;  // baseline to baseline
inline constexpr int kTickLengthPx = 5;
inline constexpr int kAxisBandPx = 24;   // below the map: ticks and their labels
inline constexpr int kAxisLabelPx = 56;  // left of the map: y labels

// A BGR pixel colour as the Scalar OpenCV's drawing takes.
inline cv::Scalar ToScalar(const cv::Vec3b& bgr) { return cv::Scalar(bgr[0], bgr[1], bgr[2]); }

void PutText(cv::Mat& image, const std::string& text, cv::Point baseline_left);
int TextWidth(const std::string& text);

// `text` split at spaces into lines no wider than `width_px` (a word wider
// than that alone on its line, cut at the width), so a caption fits.
std::vector<std::string> WrapText(const std::string& text, int width_px);

// Round values (1, 2 or 5 times a power of ten) in [lo, hi], spaced so that
// at `px_per_unit` consecutive ticks are at least `min_spacing_px` apart.
std::vector<double> NiceTicks(double lo, double hi, double px_per_unit, int min_spacing_px);

// A tick value as text, with as many decimals as the spacing needs.
std::string TickText(double value, double spacing);

// Ticks with labels in metres along the map's bottom and left edges.
void DrawAxes(const core::GridGeometry& grid, RenderedMap& out);

// The region's outline, closed, light under dark.
void DrawRegion(const core::GridGeometry& grid, const std::vector<Eigen::Vector2d>& region_m,
                RenderedMap& out);

// A triangle at the robot's position pointing along its heading.
void DrawRobot(const core::GridGeometry& grid, const MapPose2& robot, RenderedMap& out);

// A bar of a round length, 60 to 200 px long, at `left` (its top-left
// corner), labelled in metres; fills out.scale_bar*.
void DrawScaleBar(const core::GridGeometry& grid, cv::Point left, RenderedMap& out);

}  // namespace locus::client::internal

#endif  // LOCUS_CLIENT_INTERNAL_MAP_ANNOTATION_H_
