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
  // The frames to examine, newest first, each with the subimage that sees
  // the map's prism; pixels not loaded (BuildMap loads them batch by batch).
  std::vector<FrameSubimage> selected;
  // Frames over the map's region left out beyond the cap on the frames a
  // map examines.
  int frames_beyond_cap = 0;
  std::size_t frame_budget_bytes = MapBudget{}.frame_bytes;
  // Fixed when the job is selected: the map reflects the corrections in
  // force when it was asked for.
  ElevationCorrections corrections;
};

// Resolves the map frame of `request`: identity for WORLD, the body pose
// of the newest frame of its source for BODY_CURRENT (FAILED_PRECONDITION
// when there is none), the request's pose for BODY_AT and CUSTOM. Then
// picks its frames with the Image Queue Manager's subimage query
// (ImageQueue::SelectSubimages, geometry only, no pixel read): those that
// see the map's prism (polygon x band in the map frame), newest first, at
// most max_images and at most budget.max_frames. Without a band in the
// request the query derives the solver's default band (the frames over the
// polygon, widened by `band_margin_m`) and the job searches that band. The
// frames are fixed now: later ones neither delay nor change the map.
// `request` comes from proto::MapRequestFromProto, which names a bad field
// (INVALID_ARGUMENT). `corrections` go with the job; a derived band is
// widened by the largest of them, as the corrected points may lie that much
// beyond the stored ones. Cheap enough for a gRPC thread.
absl::StatusOr<MapJob> SelectMapJob(const proto::ParsedMapRequest& request,
                                    const ImageQueue& image_queue, double band_margin_m,
                                    const MapBudget& budget, ElevationCorrections corrections = {});

// Whether a map of `request` built now would use the stored frame `key`:
// the frame is among those SelectMapJob's subimage query selects (same map
// frame, band, max_images and max_frames), geometry only, no pixel read.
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
  // The correction applied to the examined frames of each source (0 for a
  // source without one), and that of the newest examined frame's source.
  ElevationCorrections corrections;
  double newest_delta_z_m = 0.0;
};

// Puts the built map's corrections into its wire statistics.
void SetCorrectionStatistics(const BuiltMap& built, v1::MapStatistics* stats);

// Builds the job's map on the caller's thread (a map worker): loads the
// selected frames newest first (cache or store, Image Queue Manager) in
// batches of at most job.frame_budget_bytes (estimated from each frame's
// scanner before it is read; at least one frame a batch), searches with each
// batch the cells older frames may still change (core::LocusMapAccumulator:
// the map is the one the solver builds from all of them at once), and lets
// the batch go before loading the next. It stops early once no older frame
// can change the map (NEWEST, every cell KNOWN). Each frame is examined
// with its source's correction in job.corrections applied. map.stats.images_skipped
// counts the frames over the region left unexamined: beyond the cap, or
// after that early stop. The solver's errors (too many cells) as they are,
// and options.cancellation's status when it stops the map.
absl::StatusOr<BuiltMap> BuildMap(const MapJob& job, const ImageQueue& image_queue,
                                  const core::LocusSolverOptions& options);

}  // namespace locus::server::internal

#endif  // LOCUS_SERVER_INTERNAL_MAP_JOB_H_
