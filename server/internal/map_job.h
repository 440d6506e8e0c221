#ifndef LOCUS_SERVER_INTERNAL_MAP_JOB_H_
#define LOCUS_SERVER_INTERNAL_MAP_JOB_H_

#include <memory>
#include <vector>

#include "absl/status/statusor.h"
#include "core/elevation_map.h"
#include "core/locus_solver.h"
#include "core/preprocessed_frame.h"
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
};

// Snapshots the frames of `request` (its source, at most max_images, newest
// first) and resolves its map frame: identity for WORLD, the body pose of
// the newest of those frames for BODY_CURRENT (FAILED_PRECONDITION when
// there is none), the request's pose for BODY_AT and CUSTOM. `request`
// comes from proto::MapRequestFromProto, which names a bad field
// (INVALID_ARGUMENT).
absl::StatusOr<MapJob> PrepareMapJob(const proto::ParsedMapRequest& request,
                                     const ImageQueue& image_queue);

// Runs the Locus solver on the job's frames (on the caller's thread: a map
// worker).
absl::StatusOr<core::ElevationMap> SolveMapJob(const MapJob& job,
                                               const core::LocusSolverOptions& options);

}  // namespace locus::server::internal

#endif  // LOCUS_SERVER_INTERNAL_MAP_JOB_H_
