#ifndef LOCUS_SERVER_INTERNAL_MAP_JOB_H_
#define LOCUS_SERVER_INTERNAL_MAP_JOB_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "absl/status/statusor.h"
#include "core/elevation_map.h"
#include "core/locus_solver.h"
#include "core/preprocessed_frame.h"
#include "core/subimage.h"
#include "locus/v1/elevation_map.pb.h"
#include "proto/conversions.h"
#include "server/image_queue.h"

namespace locus::server::internal {

// Everything one map computation needs: the spec with its map frame
// resolved, and the frames it sees. GetElevationMap and WatchElevationMap
// both build their maps from one of these.
struct MapJob {
  core::MapSpec spec;
  v1::ReferenceFrame reference_frame = v1::REFERENCE_FRAME_UNSPECIFIED;
  std::vector<std::shared_ptr<const core::PreprocessedFrame>> frames_newest_first;
  // The subimage of each of those frames that sees the map's prism (same
  // order): what the frame contributes, for the statistics.
  std::vector<core::PixelRect> subimage_rects;
  // Frames chosen by SelectMapJob whose pixels are not loaded yet
  // (LoadMapJobFrames moves them into the two lists above).
  std::vector<FrameSubimage> selected;
};

// Resolves the map frame of `request`: identity for WORLD, the body pose
// of the newest frame of its source for BODY_CURRENT (FAILED_PRECONDITION
// when there is none), the request's pose for BODY_AT and CUSTOM. Then
// picks its frames with the Image Queue Manager's subimage query
// (ImageQueue::FramesSeeing): those that see the map's prism (polygon x
// band in the map frame), newest first, at most max_images. Without a band
// in the request the query derives the solver's default band (the frames
// over the polygon, widened by `band_margin_m`) and the job searches that
// band. The frames are fixed now: later ones neither delay nor change the
// map. `request` comes from proto::MapRequestFromProto, which names a bad
// field (INVALID_ARGUMENT).
absl::StatusOr<MapJob> PrepareMapJob(
    const proto::ParsedMapRequest& request, const ImageQueue& image_queue,
    double band_margin_m = core::LocusSolverOptions{}.band_margin_m);

// PrepareMapJob in two steps, for a caller on a gRPC thread: SelectMapJob
// resolves the map frame and picks the frames (geometry only, no pixel
// read: it fixes the frames at once), LoadMapJobFrames then reads their
// pixels (cache or store) on a worker; a frame reclaimed in between is
// left out.
absl::StatusOr<MapJob> SelectMapJob(
    const proto::ParsedMapRequest& request, const ImageQueue& image_queue,
    double band_margin_m = core::LocusSolverOptions{}.band_margin_m);
void LoadMapJobFrames(const ImageQueue& image_queue, MapJob* job);

// Whether a map of `request` built now would use the stored frame `key`:
// the frame is among those PrepareMapJob's subimage query selects (same
// map frame, band and max_images), geometry only, no pixel read. Watches
// ask this of each new frame: one the map would not use cannot change it.
bool MapWouldUseFrame(const proto::ParsedMapRequest& request, const ImageQueue& image_queue,
                      const storage::FrameKey& key, double band_margin_m);

// Full-image bytes minus subimage bytes over the job's frames
// (kSubimageBytesPerPixel per pixel).
uint64_t BytesSavedBySubimaging(const MapJob& job);

// Runs the Locus solver on the job's frames (on the caller's thread: a map
// worker).
absl::StatusOr<core::ElevationMap> SolveMapJob(const MapJob& job,
                                               const core::LocusSolverOptions& options);

}  // namespace locus::server::internal

#endif  // LOCUS_SERVER_INTERNAL_MAP_JOB_H_
