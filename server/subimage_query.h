#ifndef LOCUS_SERVER_SUBIMAGE_QUERY_H_
#define LOCUS_SERVER_SUBIMAGE_QUERY_H_

// The Image Queue Manager's subimage query (paper section 4.2): which
// stored frames see a region's prism, and which rectangle of each. The
// selection is SubimageSelector::Select (ImageQueue::SelectSubimages), the
// pixels ImageQueue::LoadSubimages; these are its types and the
// geometry around it.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/locus_solver.h"
#include "core/polygon.h"
#include "core/pose.h"
#include "core/preprocessed_frame.h"
#include "core/subimage.h"
#include "server/footprint_index.h"

namespace locus::server {

// A subimage carries a float32 range and a uint8 edge flag per pixel (the
// Subimage message's payload): what subimaging saves is counted in these.
inline constexpr uint64_t kSubimageBytesPerPixel = 5;

// One frame that sees a region, and the rectangle of its image that does.
struct FrameSubimage {
  std::shared_ptr<const FrameGeometry> geometry;  // key, pose, scanner, footprint
  core::PixelRect rect;                           // not empty
  // The pixels: null until loaded (ImageQueue::LoadSubimages).
  std::shared_ptr<const core::PreprocessedFrame> frame;
};

// Bytes of the whole image minus those of the rectangle.
uint64_t BytesSavedBySubimage(const core::ScannerModel& scanner, const core::PixelRect& rect);

struct SubimageQuery {
  core::Polygon2 polygon;  // region frame x-y, metres
  // Region frame z. Absent: the span (along the region's z) of the valid
  // points of the frames whose footprint meets the polygon, widened by
  // band_margin_m: what the Locus solver searches when a map request gives
  // no band.
  std::optional<core::ElevationBand> band;
  core::Pose3 region_in_world = core::Pose3::Identity();
  std::string source_id;  // empty: every source
  int max_images = 0;     // frames with a non-empty rectangle, newest first; 0: no cap
  double band_margin_m = 0.5;
  core::SubimageOptions subimage;
};

struct SubimageSelection {
  // The band the rectangles were computed for; absent when the query gave
  // none and no frame lies over the polygon.
  std::optional<core::ElevationBand> band;
  std::vector<FrameSubimage> frames;  // newest acquisition first
  // Frames left unexamined once max_images were selected: those whose
  // ground footprint meets the prism's shadow (their rectangles are not
  // worked out, so a few may not see the prism after all).
  int frames_beyond_cap = 0;
};

// The frames over a query's region before any rectangle is worked out
// (SubimageSelector::Candidates).
struct SubimageCandidates {
  // As SubimageSelection's: absent when the query gave none and no frame
  // lies over the polygon (then frames is empty).
  std::optional<core::ElevationBand> band;
  std::vector<std::shared_ptr<const FrameGeometry>> frames;  // newest acquisition first
};

// The rectangle of `frame`'s image that sees `prism` (core::SubimageRect on
// its geometry); empty when none does.
inline core::PixelRect SubimageRectOf(const FrameGeometry& frame, const core::RegionPrism& prism,
                                      const core::SubimageOptions& options) {
  return core::SubimageRect(frame.scanner, frame.sensor_in_world, prism, options);
}

// Where the prism lies in the world x-y plane (for the footprint index):
// the polygon itself for a level region frame (z along the world's), else
// the convex hull of the prism's corners (of the polygon at z = 0 when the
// band is not known yet).
core::Polygon2 RegionShadowWorld(const core::Polygon2& polygon, const core::Pose3& region_in_world,
                                 const std::optional<core::ElevationBand>& band);

// The span along the region frame's z of the frames' valid points (the
// corners of their world bounding boxes), widened by `margin_m`; absent
// when no frame has a valid point. The same rule as the Locus solver's
// default band.
std::optional<core::ElevationBand> BandOverFrames(
    const std::vector<std::shared_ptr<const FrameGeometry>>& frames,
    const core::Pose3& region_in_world, double margin_m);

}  // namespace locus::server

#endif  // LOCUS_SERVER_SUBIMAGE_QUERY_H_
