#include "server/internal/map_job.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "core/elevation_correction.h"
#include "core/status_macros.h"
#include "server/frame_cache.h"
#include "server/internal/map_open_region.h"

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

// A request's cap on the frames examined within the server's: 0 (none)
// and anything above `max_frames` become `max_frames`.
int CappedMaxImages(int requested, int max_frames) {
  return requested > 0 ? std::min(requested, max_frames) : max_frames;
}

// Where BuildMap is in the job's candidates.
struct BatchCursor {
  std::size_t next = 0;  // the next candidate to look at
  int selected = 0;      // candidates with a rectangle, towards spec.max_images
  int passed_over = 0;   // of those, the ones that could say nothing of the open cells
};

// The next batch of the job's frames from candidate `cursor->next` on: the
// next ones whose rectangle over `prism` is not empty and that may say
// something of the `open` region (all of them when it is absent), at most
// `max_count` (> 0) and as many as job.frame_budget_bytes holds (at least
// one), their pixels loaded; stops where `cursor->selected` reaches
// spec.max_images. A frame with a rectangle counts towards that cap whether
// it is loaded or passed over, so that the frames a map may use are the
// same with or without the pre-filter. A frame reclaimed since its
// selection is left out.
std::vector<FrameSubimage> LoadBatch(const MapJob& job, const ImageQueue& image_queue,
                                     const core::RegionPrism& prism,
                                     const std::optional<OpenRegion>& open, int max_count,
                                     BatchCursor* cursor) {
  std::vector<FrameSubimage> batch;
  std::size_t batch_bytes = 0;
  while (cursor->next < job.candidates.size() && static_cast<int>(batch.size()) < max_count &&
         (job.spec.max_images <= 0 || cursor->selected < job.spec.max_images)) {
    const std::shared_ptr<const FrameGeometry>& frame = job.candidates[cursor->next];
    const std::size_t bytes = DecodedFrameBytes(frame->scanner);
    if (!batch.empty() && batch_bytes + bytes > job.frame_budget_bytes) break;
    ++cursor->next;
    const core::PixelRect rect = SubimageRectOf(*frame, prism, core::SubimageOptions{});
    if (rect.empty()) continue;  // its footprint meets the shadow, its view misses the prism
    ++cursor->selected;
    if (open && !MaySayAnythingOf(*frame, *open)) {
      ++cursor->passed_over;  // sees only settled cells: not read at all
      continue;
    }
    batch.push_back(FrameSubimage{frame, rect, nullptr});
    batch_bytes += bytes;
  }
  return image_queue.LoadSubimages(std::move(batch));
}

// The first batch's frames (as many as MapBudget::settle_views: a fused
// map over ground the newest frames cover settles in it), and where batches
// stop doubling: a frame is passed over or read by the open cells left
// after the batch before, so the larger a batch, the more of its frames
// are read for cells that settle within it (over a kept soak store, 16
// rather than unbounded took 13% less server CPU a foothold map).
constexpr int kFirstBatchFrames = 8;
constexpr int kMaxBatchFrames = 16;

double CorrectionOf(const ElevationCorrections& corrections, const std::string& source_id) {
  const auto found = corrections.find(source_id);
  return found == corrections.end() ? 0.0 : found->second;
}

}  // namespace

void SetCorrectionStatistics(const BuiltMap& built, v1::MapStatistics* stats) {
  for (const auto& [source_id, delta_z_m] : built.corrections) {
    v1::ElevationCorrection* correction = stats->add_corrections();
    correction->set_source_id(source_id);
    correction->set_delta_z_m(delta_z_m);
  }
  stats->set_delta_z_m(built.newest_delta_z_m);
}

absl::StatusOr<MapJob> SelectMapJob(const proto::ParsedMapRequest& request,
                                    const ImageQueue& image_queue, double band_margin_m,
                                    const MapBudget& budget, ElevationCorrections corrections) {
  MapJob job;
  job.reference_frame = request.reference_frame;
  job.spec = request.spec;
  absl::StatusOr<core::Pose3> map_in_world = ResolveMapInWorld(request, image_queue);
  if (!map_in_world.ok()) return map_in_world.status();
  job.spec.map_in_world = *map_in_world;
  job.spec.max_images = CappedMaxImages(job.spec.max_images, budget.max_frames);
  // Only the frames over the map: the Image Queue Manager's subimage query
  // over the map's prism, rectangles left for BuildMap.
  SubimageCandidates candidates =
      image_queue.SelectCandidates(MapQuery(job.spec, request.source_id, band_margin_m));
  job.spec.band = candidates.band;
  if (job.spec.band.has_value() && !request.spec.band.has_value()) {
    double largest_m = 0.0;
    for (const auto& [source, delta_z_m] : corrections) {
      largest_m = std::max(largest_m, std::abs(delta_z_m));
    }
    job.spec.band->min_m -= largest_m;
    job.spec.band->max_m += largest_m;
  }
  job.corrections = std::move(corrections);
  job.candidates = std::move(candidates.frames);
  job.frame_budget_bytes = budget.frame_bytes;
  job.settle_views = budget.settle_views;
  job.pass_over_settled = budget.pass_over_settled;
  return job;
}

int MapJob::ExpectedFrames() const {
  int frames = std::min(static_cast<int>(candidates.size()), spec.max_images);
  if (settle_views > 0) frames = std::min(frames, 2 * settle_views);
  return frames;
}

bool MapWouldUseFrame(const proto::ParsedMapRequest& request, const ImageQueue& image_queue,
                      const storage::FrameKey& key, double band_margin_m, int max_frames) {
  core::MapSpec spec = request.spec;
  absl::StatusOr<core::Pose3> map_in_world = ResolveMapInWorld(request, image_queue);
  if (!map_in_world.ok()) return false;
  spec.map_in_world = *map_in_world;
  spec.max_images = CappedMaxImages(spec.max_images, max_frames);
  const SubimageQuery query = MapQuery(spec, request.source_id, band_margin_m);
  const SubimageCandidates candidates = image_queue.SelectCandidates(query);
  if (!candidates.band) return false;
  const core::RegionPrism prism{spec.polygon, *candidates.band, spec.map_in_world};
  int used = 0;
  for (const std::shared_ptr<const FrameGeometry>& frame : candidates.frames) {
    if (spec.max_images > 0 && used >= spec.max_images) return false;
    if (SubimageRectOf(*frame, prism, query.subimage).empty()) continue;
    if (frame->key == key) return true;
    ++used;
  }
  return false;
}

absl::StatusOr<BuiltMap> BuildMap(const MapJob& job, const ImageQueue& image_queue,
                                  const core::LocusSolverOptions& options) {
  BuiltMap built;
  if (!job.spec.band) {  // no frame over the polygon: nothing to search
    LOCUS_ASSIGN_OR_RETURN(built.map, core::LocusSolver(options).Solve(job.spec, {}));
    built.map.stats.images_skipped = static_cast<int>(job.candidates.size());
    return built;
  }
  core::LocusSolverOptions settling = options;
  settling.settle_views = job.settle_views;
  LOCUS_ASSIGN_OR_RETURN(core::LocusMapAccumulator accumulator,
                         core::LocusMapAccumulator::Create(job.spec, settling));
  const core::RegionPrism prism{job.spec.polygon, *job.spec.band, job.spec.map_in_world};
  double largest_correction_m = 0.0;
  for (const auto& [source, delta_z_m] : job.corrections) {
    largest_correction_m = std::max(largest_correction_m, std::abs(delta_z_m));
  }
  BatchCursor cursor;
  // Batches of 8, then 16: a map the newest few frames settle loads those,
  // and one that needs more takes batches, not one per frame.
  int batch_frames = kFirstBatchFrames;
  // After the first batch, older frames are asked whether they may say
  // anything of the cells still open before they are read.
  std::optional<OpenRegion> open;
  while (cursor.next < job.candidates.size() && !accumulator.Settled() &&
         (job.spec.max_images <= 0 || cursor.selected < job.spec.max_images)) {
    if (job.pass_over_settled && built.batches > 0) {
      open = OpenRegionOf(accumulator, prism, largest_correction_m);
    }
    const std::vector<FrameSubimage> batch =
        LoadBatch(job, image_queue, prism, open, batch_frames, &cursor);
    batch_frames = std::min(2 * batch_frames, kMaxBatchFrames);
    if (batch.empty()) continue;
    std::vector<const core::PreprocessedFrame*> frames;
    // Corrected copies share the stored frames' pixels; they live for the batch.
    std::vector<std::unique_ptr<core::PreprocessedFrame>> corrected;
    std::size_t held_bytes = 0;
    for (const FrameSubimage& subimage : batch) {
      const double delta_z_m = CorrectionOf(job.corrections, subimage.frame->frame.source_id);
      built.corrections[subimage.frame->frame.source_id] = delta_z_m;
      if (built.subimages == 0 && frames.empty()) built.newest_delta_z_m = delta_z_m;
      if (delta_z_m != 0.0) {
        corrected.push_back(std::make_unique<core::PreprocessedFrame>(
            core::WithElevationCorrection(*subimage.frame, delta_z_m)));
        frames.push_back(corrected.back().get());
      } else {
        frames.push_back(subimage.frame.get());
      }
      held_bytes += DecodedFrameBytes(*subimage.frame);
      built.bytes_saved_by_subimaging +=
          BytesSavedBySubimage(subimage.geometry->scanner, subimage.rect);
    }
    built.peak_frame_bytes = std::max(built.peak_frame_bytes, held_bytes);
    built.subimages += batch.size();
    ++built.batches;
    LOCUS_RETURN_IF_ERROR(accumulator.Add(frames));
  }
  built.map = std::move(accumulator).Finish();
  built.map.stats.images_skipped =
      static_cast<int>(job.candidates.size() - cursor.next) + cursor.passed_over;
  built.passed_over = cursor.passed_over;
  return built;
}

}  // namespace locus::server::internal
