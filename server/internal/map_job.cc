#include "server/internal/map_job.h"

#include <string>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace locus::server::internal {

absl::StatusOr<MapJob> PrepareMapJob(const proto::ParsedMapRequest& request,
                                     const ImageQueue& image_queue, double band_margin_m) {
  MapJob job;
  job.reference_frame = request.reference_frame;
  job.spec = request.spec;
  switch (request.reference_frame) {
    case v1::REFERENCE_FRAME_WORLD:
      job.spec.map_in_world = core::Pose3::Identity();
      break;
    case v1::REFERENCE_FRAME_BODY_CURRENT: {
      const std::vector<FrameInfo> newest = image_queue.Infos(request.source_id, 1);
      if (newest.empty()) {
        return absl::FailedPreconditionError(absl::StrCat(
            "reference_frame: BODY_CURRENT needs a stored frame",
            request.source_id.empty() ? std::string()
                                      : absl::StrCat(" of source_id '", request.source_id, "'"),
            ", and there is none"));
      }
      job.spec.map_in_world = newest.front().robot.body_in_world;
      break;
    }
    case v1::REFERENCE_FRAME_BODY_AT:
    case v1::REFERENCE_FRAME_CUSTOM:
      break;  // the parsed spec carries pose_in_world
    default:
      return absl::InvalidArgumentError(absl::StrCat("reference_frame: unsupported value ",
                                                     static_cast<int>(request.reference_frame)));
  }
  // Only the frames that see the map: the Image Queue Manager's subimage
  // query over the map's prism.
  SubimageQuery query;
  query.polygon = job.spec.polygon;
  query.band = job.spec.band;
  query.region_in_world = job.spec.map_in_world;
  query.source_id = request.source_id;
  query.max_images = job.spec.max_images;
  query.band_margin_m = band_margin_m;
  SubimageSelection selection = image_queue.FramesSeeing(query);
  job.spec.band = selection.band;
  job.frames_newest_first.reserve(selection.frames.size());
  job.subimage_rects.reserve(selection.frames.size());
  for (FrameSubimage& subimage : selection.frames) {
    job.frames_newest_first.push_back(std::move(subimage.frame));
    job.subimage_rects.push_back(subimage.rect);
  }
  return job;
}

uint64_t BytesSavedBySubimaging(const MapJob& job) {
  uint64_t saved = 0;
  for (std::size_t i = 0; i < job.frames_newest_first.size() && i < job.subimage_rects.size(); ++i) {
    saved += BytesSavedBySubimage(job.frames_newest_first[i]->frame.scanner, job.subimage_rects[i]);
  }
  return saved;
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
