#include "server/internal/map_job.h"

#include <string>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace locus::server::internal {

absl::StatusOr<MapJob> PrepareMapJob(const proto::ParsedMapRequest& request,
                                     const ImageQueue& image_queue) {
  MapJob job;
  job.reference_frame = request.reference_frame;
  job.spec = request.spec;
  // The snapshot fixes the frames this map sees: frames arriving later
  // neither delay it nor change it.
  job.frames_newest_first = image_queue.Snapshot(request.source_id, job.spec.max_images);
  switch (request.reference_frame) {
    case v1::REFERENCE_FRAME_WORLD:
      job.spec.map_in_world = core::Pose3::Identity();
      break;
    case v1::REFERENCE_FRAME_BODY_CURRENT:
      if (job.frames_newest_first.empty()) {
        return absl::FailedPreconditionError(absl::StrCat(
            "reference_frame: BODY_CURRENT needs a stored frame",
            request.source_id.empty() ? std::string()
                                      : absl::StrCat(" of source_id '", request.source_id, "'"),
            ", and there is none"));
      }
      job.spec.map_in_world = job.frames_newest_first.front()->frame.robot.body_in_world;
      break;
    case v1::REFERENCE_FRAME_BODY_AT:
    case v1::REFERENCE_FRAME_CUSTOM:
      break;  // the parsed spec carries pose_in_world
    default:
      return absl::InvalidArgumentError(absl::StrCat("reference_frame: unsupported value ",
                                                     static_cast<int>(request.reference_frame)));
  }
  return job;
}

absl::StatusOr<core::ElevationMap> SolveMapJob(const MapJob& job,
                                               const core::LocusSolverOptions& options) {
  std::vector<const core::PreprocessedFrame*> frames;
  frames.reserve(job.frames_newest_first.size());
  for (const auto& frame : job.frames_newest_first) frames.push_back(frame.get());
  const core::LocusSolver solver(options);
  return solver.Solve(job.spec, frames);
}

}  // namespace locus::server::internal
