#ifndef LOCUS_CLIENT_COMPENSATION_PLOT_H_
#define LOCUS_CLIENT_COMPENSATION_PLOT_H_

// The paper's Figure 8 for a source: each step's elevation error (dots) and
// the correction in force after it (a line) against the step number, the
// closed-loop steps shaded, a zero line; metres on the left in centimetres.

#include <cstdint>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "locus/v1/terrain_map_service.pb.h"
#include "opencv2/core.hpp"

namespace locus::client {

// Colours (BGR).
inline const cv::Vec3b kPlotBackgroundBgr(255, 255, 255);
inline const cv::Vec3b kClosedLoopShadeBgr(225, 245, 225);  // closed-loop steps (pale green)
inline const cv::Vec3b kStepErrorBgr(180, 90, 20);          // error dots (blue)
inline const cv::Vec3b kDeltaZBgr(30, 30, 210);             // delta_z line (red)
inline const cv::Vec3b kZeroLineBgr(150, 150, 150);

struct CompensationPlot {
  cv::Mat image;       // CV_8UC3
  cv::Rect plot_area;  // the axes' inside
  uint64_t first_step = 0;
  uint64_t last_step = 0;
  double min_m = 0.0;  // the vertical axis
  double max_m = 0.0;

  // The picture pixel of (step, z metres).
  cv::Point PointAt(uint64_t step, double z_m) const;
};

// Plots compensation.history (steps with a NaN error get no dot).
// INVALID_ARGUMENT when the history is empty or the size is below 200 x 120.
absl::StatusOr<CompensationPlot> RenderCompensationPlot(const v1::Compensation& compensation,
                                                        int width_px = 960, int height_px = 420);

// Renders and writes a PNG; FAILED_PRECONDITION naming `path`.
absl::Status WriteCompensationPng(const v1::Compensation& compensation, const std::string& path);

}  // namespace locus::client

#endif  // LOCUS_CLIENT_COMPENSATION_PLOT_H_
