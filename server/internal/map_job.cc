#include "server/internal/map_job.h"

#include <string>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace locus::server::internal {

namespace {

// The map frame of `request` in the world now.
absl::StatusOr<core::Pose3> ResolveMapInWorld(const proto::ParsedMapRequest& request,
                                              const ImageQueue& image_queue) {
  switch (request.reference_frame) {
    case v1::REFERENCE_FRAME_WORLD:
      return core::Pose3::Identity();
    case v1::REFERENCE_FRAME_BODY_CURRENT: {
      const std::vector<FrameInfo> newest = image_queue.Infos(request.source_id, 1);
      if (newest.empty()) {
        return absl::FailedPreconditionError(absl::StrCat(
            "reference_frame: BODY_CURRENT needs a stored frame",
            request.source_id.empty() ? std::string()
                                      : absl::StrCat(" of source_id '", request.source_id, "'"),
            ", and there is none"));
      }
      return newest.front().robot.body_in_world;
    }
    case v1::REFERENCE_FRAME_BODY_AT:
    case v1::REFERENCE_FRAME_CUSTOM:
      return request.spec.map_in_world;  // the parsed spec carries pose_in_world
    default:
      return absl::InvalidArgumentError(absl::StrCat("reference_frame: unsupported value ",
                                                     static_cast<int>(request.reference_frame)));
  }
}

// The subimage query over the prism of `spec` (its map frame resolved).
SubimageQuery MapQuery(const core::MapSpec& spec, const std::string& source_id,
                       double band_margin_m) {
  SubimageQuery query;
  query.polygon = spec.polygon;
  query.band = spec.band;
  query.region_in_world = spec.map_in_world;
  query.source_id = source_id;
  query.max_images = spec.max_images;
  query.band_margin_m = band_margin_m;
  return query;
}

}  // namespace

absl::StatusOr<MapJob> SelectMapJob(const proto::ParsedMapRequest& request,
                                    const ImageQueue& image_queue, double band_margin_m) {
  MapJob job;
  job.reference_frame = request.reference_frame;
  job.spec = request.spec;
  absl::StatusOr<core::Pose3> map_in_world = ResolveMapInWorld(request, image_queue);
  if (!map_in_world.ok()) return map_in_world.status();
  job.spec.map_in_world = *map_in_world;
  // Only the frames that see the map: the Image Queue Manager's subimage
  // query over the map's prism.
  SubimageSelection selection =
      image_queue.SelectSubimages(MapQuery(job.spec, request.source_id, band_margin_m));
  job.spec.band = selection.band;
  job.selected = std::move(selection.frames);
  return job;
}

void LoadMapJobFrames(const ImageQueue& image_queue, MapJob* job) {
  std::vector<FrameSubimage> loaded = image_queue.LoadSubimages(std::move(job->selected));
  job->selected.clear();
  job->frames_newest_first.reserve(job->frames_newest_first.size() + loaded.size());
  job->subimage_rects.reserve(job->subimage_rects.size() + loaded.size());
  for (FrameSubimage& subimage : loaded) {
    job->frames_newest_first.push_back(std::move(subimage.frame));
    job->subimage_rects.push_back(subimage.rect);
  }
}

absl::StatusOr<MapJob> PrepareMapJob(const proto::ParsedMapRequest& request,
                                     const ImageQueue& image_queue, double band_margin_m) {
  absl::StatusOr<MapJob> job = SelectMapJob(request, image_queue, band_margin_m);
  if (job.ok()) LoadMapJobFrames(image_queue, &*job);
  return job;
}

bool MapWouldUseFrame(const proto::ParsedMapRequest& request, const ImageQueue& image_queue,
                      const storage::FrameKey& key, double band_margin_m) {
  core::MapSpec spec = request.spec;
  absl::StatusOr<core::Pose3> map_in_world = ResolveMapInWorld(request, image_queue);
  if (!map_in_world.ok()) return false;
  spec.map_in_world = *map_in_world;
  const SubimageSelection selection =
      image_queue.SelectSubimages(MapQuery(spec, request.source_id, band_margin_m));
  for (const FrameSubimage& subimage : selection.frames) {
    if (subimage.geometry->key == key) return true;
  }
  return false;
}

uint64_t BytesSavedBySubimaging(const MapJob& job) {
  uint64_t saved = 0;
  for (std::size_t i = 0; i < job.frames_newest_first.size() && i < job.subimage_rects.size();
       ++i) {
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
