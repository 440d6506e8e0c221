#ifndef LOCUS_SERVER_INTERNAL_MAP_JOB_H_
#define LOCUS_SERVER_INTERNAL_MAP_JOB_H_

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/elevation_map.h"
#include "core/locus_solver.h"
#include "core/preprocessed_frame.h"
#include "core/subimage.h"
#include "locus/v1/elevation_map.pb.h"
#include "proto/conversions.h"
#include "server/image_queue.h"
#include "server/map_budget.h"

namespace locus::server::internal {

// The elevation corrections in force (closed-loop compensation): delta_z,
// metres, added to t_z of sensor_in_body of each frame of a source when a
// map is built (core/elevation_correction.h). Sources not named get none.
using ElevationCorrections = std::map<std::string, double>;

// Everything one map computation needs: the spec with its map frame
// resolved, and the frames that see it. GetElevationMap and
// WatchElevationMap both build their maps from one of these.
struct MapJob {
  // Its band resolved by the subimage query; absent when no frame lies over
  // the polygon.
  core::MapSpec spec;
  v1::ReferenceFrame reference_frame = v1::REFERENCE_FRAME_UNSPECIFIED;
  // The frames over the map's region (their footprint meets the prism's
  // shadow), newest first, every one of them: BuildMap works out the
  // subimage rectangles of the newest as it examines them, batch by batch,
  // and stops once the map is settled, so that a job's cost does not grow
  // with the frames stored over its region.
  std::vector<std::shared_ptr<const FrameGeometry>> candidates;
  std::size_t frame_budget_bytes = MapBudget{}.frame_bytes;
  int settle_views = MapBudget{}.settle_views;
  bool pass_over_settled = MapBudget{}.pass_over_settled;
  // Fixed when the job is selected: the map reflects the corrections in
  // force when it was asked for.
  ElevationCorrections corrections;

  // The frames a map of this job is expected to examine, for admission: the
  // candidates, at most spec.max_images, and at most the batches that settle
  // a map the newest frames cover (the first batch of 8, or 2 x settle_views).
  int ExpectedFrames() const;
};

// Resolves the map frame of `request`: identity for WORLD, the body pose
// of the newest frame of its source for BODY_CURRENT (FAILED_PRECONDITION
// when there is none), the request's pose for BODY_AT and CUSTOM. Then
// lists its candidate frames with the Image Queue Manager's subimage query
// (ImageQueue::SelectCandidates, geometry only, no pixel read, no
// rectangle yet): those whose footprint meets the map's prism (polygon x
// band in the map frame), newest first. max_images is capped at
// budget.max_frames. Without a band in the request the query derives the
// solver's default band (the points of every candidate, widened by
// `band_margin_m`: the band, and so the map, does not depend on how many of
// them the map ends up examining) and the job searches that band. The
// frames are fixed now: later ones neither delay nor change the map.
// `request` comes from proto::MapRequestFromProto, which names a bad field
// (INVALID_ARGUMENT). `corrections` go with the job; a derived band is
// widened by the largest of them, as the corrected points may lie that much
// beyond the stored ones. Cheap enough for a gRPC thread.
absl::StatusOr<MapJob> SelectMapJob(const proto::ParsedMapRequest& request,
                                    const ImageQueue& image_queue, double band_margin_m,
                                    const MapBudget& budget, ElevationCorrections corrections = {});

// Whether a map of `request` built now would use the stored frame `key`:
// the frame is among the newest max_images candidates of SelectMapJob's
// subimage query whose rectangle is not empty (same map frame, band,
// max_images and max_frames), geometry only, no pixel read; the rectangles
// are worked out newest first only down to it.
// Watches ask this of each new frame: one the map would not use cannot
// change it.
bool MapWouldUseFrame(const proto::ParsedMapRequest& request, const ImageQueue& image_queue,
                      const storage::FrameKey& key, double band_margin_m, int max_frames);

// A map and what building it took.
struct BuiltMap {
  core::ElevationMap map;
  // Frames loaded and examined (one reclaimed since it was selected is
  // not), and for each the whole image's bytes minus its subimage's
  // (kSubimageBytesPerPixel per pixel).
  uint64_t subimages = 0;
  uint64_t bytes_saved_by_subimaging = 0;
  // The most decoded-frame bytes (DecodedFrameBytes) the build held at once,
  // and the batches it loaded.
  std::size_t peak_frame_bytes = 0;
  int batches = 0;
  // Candidates with a rectangle that were not read because they could say
  // nothing of the cells still open after the batches before
  // (internal::MaySayAnythingOf); counted in map.stats.images_skipped.
  int passed_over = 0;
  // The correction applied to the examined frames of each source (0 for a
  // source without one), and that of the newest examined frame's source.
  ElevationCorrections corrections;
  double newest_delta_z_m = 0.0;
};

// Puts the built map's corrections into its wire statistics.
void SetCorrectionStatistics(const BuiltMap& built, v1::MapStatistics* stats);

// Builds the job's map on the caller's thread (a map worker): works out the
// subimage rectangles of the candidates newest first (a frame whose
// rectangle is empty does not see the prism and is passed over), loads
// those frames (cache or store, Image Queue Manager) in batches of 8, then
// 16 frames, each within job.frame_budget_bytes (estimated from each
// frame's scanner before it is read; at least one frame a batch), searches
// with each batch the cells older frames may still change
// (core::LocusMapAccumulator: the map is the one the solver builds from all
// of them at once), and lets the batch go before loading the next. It stops
// once the map is settled (LocusMapAccumulator::Settled with
// job.settle_views: every cell KNOWN under NEWEST, or placed or bounded
// by settle_views frames) or spec.max_images frames were examined. After the
// first batch a frame that can say nothing of the cells still open
// (internal::MaySayAnythingOf: its points' box or its view misses them,
// geometry only) is passed over without being read; it still counts
// towards spec.max_images, so the map is the one of every frame up to the
// cap, and its cost follows the frames that see the open cells, not the
// frames stored over the region. Each frame
// is examined with its source's correction in job.corrections applied.
// map.stats.images_skipped counts the candidates left unexamined: beyond
// the cap, after the map settled, or passed over. The solver's errors (too many cells)
// as they are, and options.cancellation's status when it stops the map.
absl::StatusOr<BuiltMap> BuildMap(const MapJob& job, const ImageQueue& image_queue,
                                  const core::LocusSolverOptions& options);

}  // namespace locus::server::internal

#endif  // LOCUS_SERVER_INTERNAL_MAP_JOB_H_
