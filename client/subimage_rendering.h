#ifndef LOCUS_CLIENT_SUBIMAGE_RENDERING_H_
#define LOCUS_CLIENT_SUBIMAGE_RENDERING_H_

// A picture of what the Image Queue Manager returned for a region: each
// frame's whole image, with the rectangle it sent drawn in it.

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/subimage.h"
#include "opencv2/core.hpp"

namespace locus::client {

// Colours (BGR) of the panels.
inline const cv::Vec3b kOutsideSubimageBgr(64, 64, 64);  // pixels not sent
inline const cv::Vec3b kInvalidRangeBgr(0, 0, 0);        // sent, no return (NaN)
inline const cv::Vec3b kRangeEdgeBgr(255, 255, 255);     // sent, a range discontinuity
inline const cv::Vec3b kSubimageFrameBgr(0, 255, 255);   // the rectangle's outline (yellow)

// One frame's panel in the picture.
struct SubimagePanel {
  std::string source_id;
  uint64_t frame_id = 0;
  cv::Rect image_area;       // the frame's whole image, one pixel per image pixel times scale
  cv::Rect rectangle;        // the subimage inside it
  int scale = 1;             // picture pixels per image pixel
  float min_range_m = 0.0f;  // the panel's grey ramp, near (light) to far (dark)
  float max_range_m = 0.0f;
};

struct RenderedSubimages {
  cv::Mat image;  // CV_8UC3
  std::vector<SubimagePanel> panels;
};

// Panels side by side, newest (first) left, at most `max_panels`: the whole
// image of each frame dark grey, its subimage's ranges in a grey ramp
// (near light), no-return pixels black, edges white, the rectangle outlined
// in yellow; under each panel its source, frame id and rectangle.
// INVALID_ARGUMENT when there is no subimage or max_panels < 1.
absl::StatusOr<RenderedSubimages> RenderSubimages(const std::vector<core::Subimage>& subimages,
                                                  int max_panels = 4);

// Renders and writes a PNG; FAILED_PRECONDITION naming `path`.
absl::Status WriteSubimagesPng(const std::vector<core::Subimage>& subimages, int max_panels,
                               const std::string& path);

}  // namespace locus::client

#endif  // LOCUS_CLIENT_SUBIMAGE_RENDERING_H_
