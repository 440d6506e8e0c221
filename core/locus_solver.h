#ifndef LOCUS_CORE_LOCUS_SOLVER_H_
#define LOCUS_CORE_LOCUS_SOLVER_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/types/span.h"
#include "core/elevation_map.h"
#include "core/open_cells.h"
#include "core/polygon.h"
#include "core/pose.h"
#include "core/preprocessed_frame.h"

namespace locus::core {

// Heights (metres, along the map frame's z) between which the surface is
// searched.
struct ElevationBand {
  double min_m = 0.0;
  double max_m = 0.0;
};

// A band taller than this is no terrain's (and costs samples on every line).
inline constexpr double kMaxBandSpanM = 1000.0;

// OK when both limits are within +-kMaxCoordinateM, min_m < max_m and the
// span is at most kMaxBandSpanM; INVALID_ARGUMENT naming `field` otherwise.
absl::Status ValidateElevationBand(const ElevationBand& band, absl::string_view field);

// Map cell edges a request may ask for.
inline constexpr double kMinResolutionM = 1e-3;
inline constexpr double kMaxResolutionM = 100.0;

// How images that see the same cell are combined.
enum class MapPolicy {
  kNewest,  // the newest image that sees the cell decides (the paper)
  kFused,   // inverse-variance fusion of every image that sees it, outliers gated
};

// What a map request asks for, already resolved to a pose in the world.
struct MapSpec {
  Polygon2 polygon;  // vertices in the map frame's x-y plane, metres
  double resolution_m = 0.0;
  Pose3 map_in_world = Pose3::Identity();
  // When absent, the band spans the frames' valid points (in the map frame)
  // widened by LocusSolverOptions::band_margin_m.
  std::optional<ElevationBand> band;
  int max_images = 0;  // 0: every frame given
  MapPolicy policy = MapPolicy::kNewest;
};

struct LocusSolverOptions {
  int64_t max_cells = 16'000'000;  // 4000 x 4000
  double band_margin_m = 0.5;
  // Samples along a cell's vertical line move at most this many pixels apart.
  double step_pixels = 1.0;
  // Frames whose range_stddev_m reaches this locate the surface by a line
  // fitted to f over noise_fit_half_window samples either side of the first
  // sign change, rather than by refining that one bracket.
  double noise_fit_min_stddev_m = 0.02;
  int noise_fit_half_window = 8;
  // ...and over at most this view angle either side of it (2 degrees: the
  // whole window on 256-pixel, 60 degree images; +-2 pixels on 64-pixel ones).
  double noise_fit_half_window_rad = 0.035;
  // A fitted surface less than this many of its stddevs below a gap of
  // invalid pixels the line crossed above it (an occluding edge, as often
  // as not) makes the cell OCCLUDED, bounded by the sample above the gap.
  double occlusion_margin_sigmas = 2.0;
  // A cell takes no older frame once this many frames have said something
  // of it (KNOWN or OCCLUDED; > 0; 0: every frame), or once twice this many
  // have had it in view (its tile's whole column in their image, their
  // valid points around it), whatever they said. So under kNewest a cell
  // that this many newer frames saw OCCLUDED (shadowed: each saw an
  // occluding edge in front of it) keeps their tightest bound where an
  // older frame from elsewhere might have placed it, and one that twice
  // this many newer frames looked at without placing it (too far, at an
  // edge, under a leg in each) stays as they left it; KNOWN cells never
  // change (the newest KNOWN decides anyway). Under kFused a cell fuses the
  // newest this many frames that place or bound it, or those of the newest
  // twice this many that had it in view. What makes a map's cost flat in
  // the frames stored over ground the newest frames cover, and over ground
  // a robot passes again and again or stands on (the server sets it:
  // server/map_budget.h); the solver alone defaults to every frame.
  int settle_views = 0;
  // Threads for one map; 0: the machine's hardware threads. Small maps use
  // one whatever this says.
  int threads = 0;
  // Asked once the grid is laid out and before each tile of 16 x 16 cells,
  // from the solving threads at once (so it must be thread-safe and cheap): OK while the map is
  // still wanted; any other status (CANCELLED, DEADLINE_EXCEEDED) stops the solve within a tile per
  // thread, and Solve returns it. Unset: runs to the end.
  std::function<absl::Status()> cancellation;
};

// OK for a valid polygon (ValidatePolygon), a resolution in
// [kMinResolutionM, kMaxResolutionM], a valid pose (ValidatePose), a valid
// band (ValidateElevationBand) and max_images >= 0; INVALID_ARGUMENT naming
// the field (core::FieldError) otherwise.
absl::Status ValidateMapSpec(const MapSpec& spec);

// A map built from frames handed over in batches, newest first across the
// batches, so that the caller holds only one batch of frames at a time.
// Every cell carries what the frames added so far say of it (the newest
// policy's answer, the fused inverse-variance sums, the tightest bound)
// into the next batch, and a batch's cells are searched as
// LocusSolver::Solve searches its frames: however the frames are cut into
// batches, the map is Solve's over all of them at once, bit for bit. Holds
// 56 bytes a cell besides the map. Not thread-safe; Add uses
// LocusSolverOptions::threads workers.
class LocusMapAccumulator {
 public:
  // ValidateMapSpec's INVALID_ARGUMENT; INVALID_ARGUMENT naming `band` when
  // spec.band is absent (the default band spans every frame's points, which
  // no one batch knows); GridCoveringPolygon's error for a grid of more than
  // options.max_cells; the status of options.cancellation, asked once the
  // grid is laid out.
  static absl::StatusOr<LocusMapAccumulator> Create(const MapSpec& spec,
                                                    const LocusSolverOptions& options = {});

  LocusMapAccumulator(LocusMapAccumulator&&) noexcept;
  LocusMapAccumulator& operator=(LocusMapAccumulator&&) noexcept;
  ~LocusMapAccumulator();

  // Searches, in `frames_newest_first` (each older than every frame added
  // before), the cells whose answer may still change. Frames beyond
  // spec.max_images in all (when > 0) are ignored. The frames need live only
  // for the call. OK, or the status of options.cancellation when it stops
  // the batch (asked before each tile, as Solve does; the accumulator is
  // then to be dropped).
  absl::Status Add(absl::Span<const PreprocessedFrame* const> frames_newest_first);

  // True when no older frame can change the map: spec.max_images frames
  // were added, or every cell in the polygon is settled: KNOWN under
  // MapPolicy::kNewest, or said something of by options.settle_views
  // frames (> 0) under either policy.
  bool Settled() const;

  // The cells in the polygon that Settled() still waits for. Only these
  // cells are searched in a later batch, so a frame that can say nothing of
  // any of them cannot change the map: the server's map job passes such
  // frames over without reading their pixels (OpenCells::RectanglesReachedBy).
  OpenCells Open() const;

  // Frames added so far (after the max_images cap).
  int frames_added() const;

  // The map. Its statistics: images_examined = frames_added(),
  // subimages_used over every batch, compute_ms the time spent in Create,
  // Add and Finish. Leaves the accumulator empty.
  ElevationMap Finish() &&;

 private:
  struct State;
  explicit LocusMapAccumulator(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

// The Locus method (Kweon & Kanade 1992) over preprocessed frames.
class LocusSolver {
 public:
  explicit LocusSolver(LocusSolverOptions options = {}) : options_(options) {}

  // Builds the map for `spec` from `frames_newest_first`. Each cell takes
  // its vertical line, searches it from the top of the band downwards in
  // each image, newest first, for the first change of
  //   measured range - range of the point on the line
  // from positive to negative, inside quads of valid pixels, and refines it
  // by regula falsi (in a noisy image: fits a line over the samples around
  // it). Under MapPolicy::kNewest the newest image with such a crossing
  // decides (KNOWN); under kFused every image's estimate is combined by
  // inverse variance, an older one that disagrees with the newer by more
  // than 3 sigma being dropped; the fits' model errors are taken as shared
  // by the images, so they do not average down (core/README.md). A crossing that straddles a
  // discontinuity or invalid pixels makes the cell OCCLUDED with the lowest
  // free-space height as its upper bound, and so does, in a noisy image, a
  // fitted surface too close below such a gap to tell from its edge; the
  // tightest bound over the images is kept, and any KNOWN estimate
  // overrides it. Otherwise UNKNOWN. INVALID_ARGUMENT naming the field for
  // a bad spec, RESOURCE_EXHAUSTED above max_cells, the status of
  // options.cancellation when it stops the solve. (A
  // LocusMapAccumulator given every frame in one batch.)
  absl::StatusOr<ElevationMap> Solve(
      const MapSpec& spec, absl::Span<const PreprocessedFrame* const> frames_newest_first) const;

 private:
  LocusSolverOptions options_;
};

}  // namespace locus::core

#endif  // LOCUS_CORE_LOCUS_SOLVER_H_
