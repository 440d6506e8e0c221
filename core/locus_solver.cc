#include "core/locus_solver.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <thread>

#include "absl/strings/str_cat.h"
#include "core/field_error.h"
#include "core/locus_solver/frame_view.h"
#include "core/locus_solver/tile_solver.h"
#include "core/status_macros.h"

namespace locus::core {
namespace {

using solver::CellFusion;
using solver::CellSolver;
using solver::FrameView;
using solver::HeightsOfValidPoints;
using solver::ThreadsFor;
using solver::TileCandidates;

// The band spanned by the frames' valid points, in the map frame.
std::optional<ElevationBand> BandFromFrames(absl::Span<const PreprocessedFrame* const> frames,
                                            const Pose3& map_in_world, double margin_m) {
  const Pose3 world_in_map = map_in_world.inverse();
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const PreprocessedFrame* frame : frames) {
    const ElevationBand heights = HeightsOfValidPoints(*frame, world_in_map);
    lo = std::min(lo, heights.min_m);
    hi = std::max(hi, heights.max_m);
  }
  if (!(lo <= hi)) return std::nullopt;
  return ElevationBand{lo - margin_m, hi + margin_m};
}

}  // namespace

absl::Status ValidateElevationBand(const ElevationBand& band, absl::string_view field) {
  const double min_m = band.min_m, max_m = band.max_m;
  if (!(std::abs(min_m) <= kMaxCoordinateM && std::abs(max_m) <= kMaxCoordinateM && min_m < max_m &&
        max_m - min_m <= kMaxBandSpanM)) {
    return FieldError(field, absl::StrCat("min_m and max_m must be within +-", kMaxCoordinateM,
                                          " m with min_m < max_m <= min_m + ", kMaxBandSpanM,
                                          " m, got [", min_m, ", ", max_m, "]"));
  }
  return absl::OkStatus();
}

absl::Status ValidateMapSpec(const MapSpec& spec) {
  LOCUS_RETURN_IF_ERROR(ValidatePolygon(spec.polygon, "polygon"));
  LOCUS_RETURN_IF_ERROR(
      CheckFieldInRange(spec.resolution_m, kMinResolutionM, kMaxResolutionM, "m", "resolution_m"));
  LOCUS_RETURN_IF_ERROR(ValidatePose(spec.map_in_world, "pose_in_world"));
  if (spec.band) LOCUS_RETURN_IF_ERROR(ValidateElevationBand(*spec.band, "band"));
  if (spec.max_images < 0) return FieldError("max_images", "must be >= 0");
  return absl::OkStatus();
}

struct LocusMapAccumulator::State {
  MapSpec spec;  // its band set
  LocusSolverOptions options;
  GridGeometry grid;
  ElevationMap map;
  std::vector<uint8_t> inside;    // per grid cell: in the polygon
  std::vector<CellFusion> cells;  // per grid cell
  int frames_added = 0;
  std::chrono::steady_clock::duration compute_time{};
};

LocusMapAccumulator::LocusMapAccumulator(std::unique_ptr<State> state) : state_(std::move(state)) {}
LocusMapAccumulator::LocusMapAccumulator(LocusMapAccumulator&&) noexcept = default;
LocusMapAccumulator& LocusMapAccumulator::operator=(LocusMapAccumulator&&) noexcept = default;
LocusMapAccumulator::~LocusMapAccumulator() = default;

absl::StatusOr<LocusMapAccumulator> LocusMapAccumulator::Create(const MapSpec& spec,
                                                                const LocusSolverOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  LOCUS_RETURN_IF_ERROR(ValidateMapSpec(spec));
  if (!spec.band) {
    return absl::InvalidArgumentError(
        "band: a map built batch by batch needs its band (the default spans every frame)");
  }
  auto state = std::make_unique<State>();
  LOCUS_ASSIGN_OR_RETURN(state->grid,
                         GridCoveringPolygon(spec.polygon, spec.resolution_m, options.max_cells));
  state->spec = spec;
  state->options = options;
  state->map = ElevationMap::AllUnknown(state->grid, spec.map_in_world);
  state->inside = RasterizePolygon(spec.polygon, state->grid);
  state->cells.resize(state->grid.size());
  // Laying out a large grid takes a while: ask once before any frame too.
  if (options.cancellation) LOCUS_RETURN_IF_ERROR(options.cancellation());
  state->compute_time = std::chrono::steady_clock::now() - start;
  return LocusMapAccumulator(std::move(state));
}

absl::Status LocusMapAccumulator::Add(
    absl::Span<const PreprocessedFrame* const> frames_newest_first) {
  const auto start = std::chrono::steady_clock::now();
  State& state = *state_;
  absl::Span<const PreprocessedFrame* const> frames = frames_newest_first;
  if (state.spec.max_images > 0) {
    frames = frames.subspan(
        0, std::min<std::size_t>(frames.size(), state.spec.max_images - state.frames_added));
  }
  state.frames_added += static_cast<int>(frames.size());
  const GridGeometry& grid = state.grid;
  const ElevationBand& band = *state.spec.band;
  std::vector<FrameView> views;
  views.reserve(frames.size());
  for (const PreprocessedFrame* frame : frames) {
    views.emplace_back(*frame, state.spec.map_in_world, state.options);
  }
  const CellSolver cell_solver{state.spec, grid, band, views, state.options};
  const TileCandidates candidates(grid, band, state.spec.map_in_world, views);
  const int threads = ThreadsFor(state.options.threads, grid.size());
  std::vector<std::vector<uint8_t>> frame_used(threads, std::vector<uint8_t>(views.size(), 0));
  const int tile_rows = (grid.rows + TileCandidates::kTileCells - 1) / TileCandidates::kTileCells;
  const int tile_cols = (grid.cols + TileCandidates::kTileCells - 1) / TileCandidates::kTileCells;
  // Workers take the next tile as they finish one: tiles differ in cost
  // and the machine's cores in what else they run.
  std::atomic<int> next_tile{0};
  std::vector<absl::Status> stopped(threads);
  std::atomic<bool> any_stopped{false};
  const LocusSolverOptions& options = state.options;
  const auto solve_tiles = [&](int worker) {
    for (int tile = next_tile++; tile < tile_rows * tile_cols; tile = next_tile++) {
      if (any_stopped.load(std::memory_order_relaxed)) return;
      if (options.cancellation) {
        stopped[worker] = options.cancellation();
        if (!stopped[worker].ok()) {
          any_stopped = true;
          return;
        }
      }
      cell_solver.SolveTile(tile / tile_cols, tile % tile_cols, candidates, state.inside,
                            &state.cells, &frame_used[worker]);
    }
  };
  std::vector<std::thread> workers;
  for (int worker = 1; worker < threads; ++worker) workers.emplace_back(solve_tiles, worker);
  solve_tiles(0);
  for (std::thread& worker : workers) worker.join();
  for (const absl::Status& status : stopped) {
    if (!status.ok()) return status;
  }
  for (std::size_t k = 0; k < views.size(); ++k) {
    state.map.stats.subimages_used +=
        std::any_of(frame_used.begin(), frame_used.end(),
                    [k](const std::vector<uint8_t>& used) { return used[k] != 0; });
  }
  state.compute_time += std::chrono::steady_clock::now() - start;
  return absl::OkStatus();
}

bool LocusMapAccumulator::Settled() const {
  const State& state = *state_;
  if (state.spec.max_images > 0 && state.frames_added >= state.spec.max_images) return true;
  for (std::size_t index = 0; index < state.cells.size(); ++index) {
    if (state.inside[index] &&
        state.cells[index].WantsMore(state.spec.policy, state.options.settle_views)) {
      return false;
    }
  }
  return true;
}

OpenCells LocusMapAccumulator::Open() const {
  const State& state = *state_;
  const GridGeometry& grid = state.grid;
  OpenCells open;
  open.grid_ = grid;
  constexpr int kTile = OpenCells::kTileCells;
  for (int row0 = 0; row0 < grid.rows; row0 += kTile) {
    for (int col0 = 0; col0 < grid.cols; col0 += kTile) {
      OpenCells::Tile tile;
      tile.lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
      tile.hi = -tile.lo;
      for (int row = row0; row < std::min(grid.rows, row0 + kTile); ++row) {
        for (int col = col0; col < std::min(grid.cols, col0 + kTile); ++col) {
          const std::size_t index = grid.Index(row, col);
          if (!state.inside[index] ||
              !state.cells[index].WantsMore(state.spec.policy, state.options.settle_views)) {
            continue;
          }
          // The slack the tile solver gives LineMayMeetFrame.
          const solver::LineBox line =
              solver::LineWorldBox(state.spec.map_in_world, grid.CellCenter(row, col),
                                   *state.spec.band, grid.resolution_m);
          tile.cells.push_back(OpenCells::Cell{row, col, line.lo, line.hi});
          tile.lo = tile.lo.cwiseMin(line.lo);
          tile.hi = tile.hi.cwiseMax(line.hi);
        }
      }
      if (!tile.cells.empty()) open.tiles_.push_back(std::move(tile));
    }
  }
  return open;
}

int LocusMapAccumulator::frames_added() const { return state_->frames_added; }

ElevationMap LocusMapAccumulator::Finish() && {
  const auto start = std::chrono::steady_clock::now();
  State& state = *state_;
  ElevationMap map = std::move(state.map);
  for (std::size_t index = 0; index < state.cells.size(); ++index) {
    if (state.inside[index]) state.cells[index].WriteTo(index, &map);
  }
  map.stats.images_examined = state.frames_added;
  map.CountLabels();
  map.stats.compute_ms = std::chrono::duration<double, std::milli>(
                             state.compute_time + (std::chrono::steady_clock::now() - start))
                             .count();
  state_.reset();
  return map;
}

absl::StatusOr<ElevationMap> LocusSolver::Solve(
    const MapSpec& spec, absl::Span<const PreprocessedFrame* const> frames_newest_first) const {
  const auto start = std::chrono::steady_clock::now();
  LOCUS_RETURN_IF_ERROR(ValidateMapSpec(spec));
  absl::Span<const PreprocessedFrame* const> frames = frames_newest_first;
  if (spec.max_images > 0 && frames.size() > static_cast<std::size_t>(spec.max_images)) {
    frames = frames.subspan(0, spec.max_images);
  }
  MapSpec resolved = spec;
  if (!resolved.band) {
    resolved.band = BandFromFrames(frames, spec.map_in_world, options_.band_margin_m);
  }
  ElevationMap map;
  if (resolved.band) {
    LOCUS_ASSIGN_OR_RETURN(LocusMapAccumulator accumulator,
                           LocusMapAccumulator::Create(resolved, options_));
    LOCUS_RETURN_IF_ERROR(accumulator.Add(frames));
    map = std::move(accumulator).Finish();
  } else {
    // No frame has a valid point: nothing to search.
    LOCUS_ASSIGN_OR_RETURN(
        const GridGeometry grid,
        GridCoveringPolygon(spec.polygon, spec.resolution_m, options_.max_cells));
    if (options_.cancellation) LOCUS_RETURN_IF_ERROR(options_.cancellation());
    map = ElevationMap::AllUnknown(grid, spec.map_in_world);
    map.stats.images_examined = static_cast<int>(frames.size());
    map.CountLabels();
  }
  map.stats.compute_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return map;
}

}  // namespace locus::core
