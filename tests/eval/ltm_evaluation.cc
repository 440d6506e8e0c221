#include "tests/eval/ltm_evaluation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <thread>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/baseline/height_map_fusion.h"
#include "core/grid_geometry.h"
#include "core/polygon.h"
#include "core/preprocessed_frame.h"
#include "core/status_macros.h"
#include "sensor_bridge/sim/dem_terrain.h"
#include "sensor_bridge/sim/terrains.h"
#include "sensor_bridge/sim/visibility.h"
#include "sensor_bridge/sim/walk.h"
#include "tests/eval/surface_continuity.h"
#include "tests/support/terrain_truth.h"

namespace locus::eval {
namespace {

constexpr double kFootholdSideM = 1.0;
constexpr double kFootholdResolutionM = 0.025;
constexpr double kCoarseM = 0.10;
constexpr double kFineM = 0.02;
constexpr double kNoiseZeroBoundSlackM = 0.01;
constexpr double kPaperNoiseM = 0.10;

double Ratio(int64_t num, int64_t den) {
  return den > 0 ? static_cast<double>(num) / static_cast<double>(den) : std::nan("");
}

}  // namespace

RequestTruth ComputeRequestTruth(const core::GridGeometry& grid, const core::Polygon2& polygon,
                                 const sim::VisibilityOracle& oracle,
                                 const std::vector<FrameTruth>& frames_newest_first,
                                 double max_range_m, double jump_m, int threads) {
  RequestTruth truth;
  truth.grid = grid;
  truth.inside = core::RasterizePolygon(polygon, grid);
  const std::size_t n = grid.size();
  truth.height_m.assign(n, 0.0);
  truth.seen.assign(n, 0);
  truth.seen_one_surface.assign(n, 0);
  truth.in_view.assign(n, 0);
  truth.max_abs_ray_z.assign(n, 0.0f);
  const sim::HeightField& terrain = oracle.terrain();
  const core::ScannerModel& scanner = oracle.scanner();
  const auto work = [&](int row_begin, int row_step) {
    for (int r = row_begin; r < grid.rows; r += row_step) {
      for (int c = 0; c < grid.cols; ++c) {
        const std::size_t i = grid.Index(r, c);
        const Eigen::Vector2d xy = grid.CellCenter(r, c);
        truth.height_m[i] = terrain.HeightAt(xy.x(), xy.y());
        if (!truth.inside[i] || !terrain.Contains(xy.x(), xy.y())) continue;
        const Eigen::Vector3d target(xy.x(), xy.y(), truth.height_m[i]);
        for (const FrameTruth& frame : frames_newest_first) {
          const std::optional<core::PixelProjection> pixel =
              scanner.Project(frame.world_in_sensor * target);
          if (!pixel || !scanner.Contains(pixel->row, pixel->col)) continue;
          // A bound may come from a frame whose view holds the line above
          // the cell but not the cell's surface (beyond max range): its
          // noise slack counts too.
          const Eigen::Vector3d ray = target - frame.sensor_in_world.translation();
          truth.max_abs_ray_z[i] =
              std::max(truth.max_abs_ray_z[i], static_cast<float>(std::abs(ray.z()) / ray.norm()));
          if (pixel->range_m > max_range_m) continue;
          truth.in_view[i] = 1;
          if (truth.seen_one_surface[i] ||
              oracle.Classify(frame.sensor_in_world, frame.world_in_sensor, xy.x(), xy.y()) !=
                  sim::PointVisibility::kVisible) {
            continue;
          }
          truth.seen[i] = 1;
          truth.seen_one_surface[i] = QuadSeesOneSurface(
              terrain, scanner, frame.sensor_in_world, static_cast<int>(std::floor(pixel->row)),
              static_cast<int>(std::floor(pixel->col)), max_range_m);
        }
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work, t, threads);
  work(0, std::max(threads, 1));
  for (std::thread& thread : pool) thread.join();
  truth.near_discontinuity = ::locus::testing::NearDiscontinuity(grid, truth.height_m, jump_m);
  return truth;
}

void ScoreMap(const core::ElevationMap& map, const RequestTruth& truth, double noise_sigma_m,
              Metrics& metrics) {
  for (std::size_t i = 0; i < truth.grid.size(); ++i) {
    if (!truth.inside[i]) continue;
    const core::CellLabel label = map.LabelAt(i);
    const double error =
        label == core::CellLabel::kKnown ? map.elevation_m[i] - truth.height_m[i] : 0.0;
    if (label == core::CellLabel::kKnown) {
      const double sigmas = std::abs(error) / map.stddev_m[i];
      const auto count = [sigmas](Calibration& calibration) {
        ++calibration.known;
        for (int k = 0; k < 3; ++k) calibration.beyond[k] += sigmas > k + 1;
      };
      count(metrics.calibration_all);
      if (truth.near_discontinuity[i]) {
        ++metrics.known_excluded;
      } else {
        ++metrics.known_scored;
        metrics.sum_sq_error_m2 += error * error;
        count(metrics.calibration);
      }
    }
    if (truth.seen_one_surface[i]) {
      ++metrics.one_surface;
      metrics.one_surface_occluded += label == core::CellLabel::kOccluded;
    }
    if (truth.seen[i]) {
      ++metrics.truly_seen;
      if (label == core::CellLabel::kKnown) ++metrics.truly_seen_known;
    } else if (truth.in_view[i]) {
      ++metrics.truly_occluded;
      if (label == core::CellLabel::kKnown) {
        ++metrics.truly_occluded_known;
        if (std::abs(error) > 3.0 * map.stddev_m[i]) ++metrics.false_known;
      }
    }
    if (label == core::CellLabel::kOccluded) {
      ++metrics.occluded;
      // A cell in no frame's image got its bound from the line above it:
      // its rays' |z| is at most 1.
      const double ray_z = truth.max_abs_ray_z[i] > 0.0f ? truth.max_abs_ray_z[i] : 1.0;
      const double slack =
          noise_sigma_m > 0.0 ? 3.0 * noise_sigma_m * ray_z : kNoiseZeroBoundSlackM;
      if (truth.height_m[i] <= map.upper_bound_m[i] + slack) ++metrics.bounds_valid;
    }
  }
}

namespace {

// Elevation (world z) and stddev of the cell of `map` whose centre lies at
// world (x, y) within 1 mm, for a map frame whose z axis is the world's.
struct CellValue {
  bool known = false;
  bool coincident = false;
  double elevation_world_m = 0.0;
  double stddev_m = 0.0;
};
CellValue ValueAt(const core::ElevationMap& map, double x_world, double y_world) {
  CellValue value;
  const Eigen::Vector3d p = map.map_in_world.inverse() * Eigen::Vector3d(x_world, y_world, 0.0);
  const core::GridGeometry& g = map.grid;
  const int c = static_cast<int>(std::floor((p.x() - g.origin_m.x()) / g.resolution_m));
  const int r = static_cast<int>(std::floor((p.y() - g.origin_m.y()) / g.resolution_m));
  if (r < 0 || c < 0 || r >= g.rows || c >= g.cols) return value;
  value.coincident = (g.CellCenter(r, c) - p.head<2>()).norm() < 1e-3;
  const std::size_t i = g.Index(r, c);
  if (map.LabelAt(i) != core::CellLabel::kKnown) return value;
  value.known = true;
  value.elevation_world_m =
      (map.map_in_world * Eigen::Vector3d(p.x(), p.y(), map.elevation_m[i])).z();
  value.stddev_m = map.stddev_m[i];
  return value;
}

// Compares `other` with `reference` at every reference cell centre.
void ScoreAgreement(const core::ElevationMap& reference, const core::ElevationMap& other,
                    Metrics& metrics) {
  const core::GridGeometry& g = reference.grid;
  for (int r = 0; r < g.rows; ++r) {
    for (int c = 0; c < g.cols; ++c) {
      const Eigen::Vector3d p =
          reference.map_in_world *
          Eigen::Vector3d(g.CellCenter(r, c).x(), g.CellCenter(r, c).y(), 0.0);
      const CellValue a = ValueAt(reference, p.x(), p.y());
      const CellValue b = ValueAt(other, p.x(), p.y());
      if (!b.coincident) continue;
      if (a.known != b.known) ++metrics.agreement_label_mismatch;
      if (!a.known || !b.known) continue;
      ++metrics.agreement_points;
      const double tolerance = std::hypot(a.stddev_m, b.stddev_m) + 1e-5;  // float rounding
      if (std::abs(a.elevation_world_m - b.elevation_world_m) <= tolerance) ++metrics.agreeing;
    }
  }
}

// A rectangle [x0, x1] x [y0, y1] of the body frame, in the world.
core::Polygon2 BodyRectangle(const core::Pose3& body_in_world, double x0, double x1, double y0,
                             double y1) {
  core::Polygon2 polygon;
  for (const auto& [x, y] : {std::pair{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}) {
    polygon.vertices_m.push_back((body_in_world * Eigen::Vector3d(x, y, 0.0)).head<2>());
  }
  return polygon;
}

absl::StatusOr<core::ElevationMap> BuildMap(
    Method method, core::MapSpec spec,
    absl::Span<const core::PreprocessedFrame* const> frames_newest_first) {
  switch (method) {
    case Method::kLocusNewest:
      spec.policy = core::MapPolicy::kNewest;
      return core::LocusSolver().Solve(spec, frames_newest_first);
    case Method::kLocusFused:
      spec.policy = core::MapPolicy::kFused;
      return core::LocusSolver().Solve(spec, frames_newest_first);
    case Method::kBaseline:
      return baseline::FuseHeightMap(spec, frames_newest_first);
  }
  return absl::InternalError("unknown method");
}

double SnapTo(double value, double step) { return std::round(value / step) * step; }

}  // namespace

const char* MethodName(Method method) {
  switch (method) {
    case Method::kLocusNewest:
      return "locus-newest";
    case Method::kLocusFused:
      return "locus-fused";
    case Method::kBaseline:
      return "kalman-baseline";
  }
  return "?";
}

void Calibration::Add(const Calibration& other) {
  known += other.known;
  for (int k = 0; k < 3; ++k) beyond[k] += other.beyond[k];
}

double Calibration::ShareBeyond(int sigmas) const { return Ratio(beyond[sigmas - 1], known); }

void Metrics::Add(const Metrics& o) {
  maps += o.maps;
  compute_ms_foothold += o.compute_ms_foothold;
  foothold_maps += o.foothold_maps;
  compute_ms_region += o.compute_ms_region;
  region_maps += o.region_maps;
  known_scored += o.known_scored;
  known_excluded += o.known_excluded;
  sum_sq_error_m2 += o.sum_sq_error_m2;
  truly_seen += o.truly_seen;
  truly_seen_known += o.truly_seen_known;
  one_surface += o.one_surface;
  one_surface_occluded += o.one_surface_occluded;
  truly_occluded += o.truly_occluded;
  truly_occluded_known += o.truly_occluded_known;
  false_known += o.false_known;
  occluded += o.occluded;
  bounds_valid += o.bounds_valid;
  agreement_points += o.agreement_points;
  agreeing += o.agreeing;
  agreement_label_mismatch += o.agreement_label_mismatch;
  calibration.Add(o.calibration);
  calibration_all.Add(o.calibration_all);
}

double Metrics::RmsM() const {
  return known_scored > 0 ? std::sqrt(sum_sq_error_m2 / static_cast<double>(known_scored))
                          : std::nan("");
}
double Metrics::Coverage() const { return Ratio(truly_seen_known, truly_seen); }
double Metrics::FalseKnownShare() const { return Ratio(false_known, truly_occluded); }
double Metrics::OneSurfaceOccludedShare() const { return Ratio(one_surface_occluded, one_surface); }
double Metrics::HiddenKnownShare() const { return Ratio(truly_occluded_known, truly_occluded); }
double Metrics::BoundValidShare() const { return Ratio(bounds_valid, occluded); }
double Metrics::AgreementShare() const { return Ratio(agreeing, agreement_points); }
double Metrics::MsPerFoothold() const {
  return foothold_maps > 0 ? compute_ms_foothold / foothold_maps : std::nan("");
}
double Metrics::MsPerRegion() const {
  return region_maps > 0 ? compute_ms_region / region_maps : std::nan("");
}

absl::StatusOr<std::vector<EvalRow>> RunEvaluation(const EvalScenario& scenario,
                                                   const EvalOptions& options) {
  sim::ScannerSimOptions scanner_options;
  scanner_options.range_noise_sigma_m = options.noise_sigma_m;
  sim::SimulatedWalk walk(scenario.terrain, sim::WalkOptions{}, scanner_options, options.seed,
                          scenario.name);
  const sim::VisibilityOracle oracle(*scenario.terrain, scanner_options.scanner,
                                     walk.scanner().effective_max_range_m());
  std::vector<std::unique_ptr<core::PreprocessedFrame>> frames;
  std::vector<FrameTruth> frame_truth;
  std::vector<Metrics> metrics(options.methods.size());
  std::vector<std::map<int, Calibration>> calibration_by_frames(options.methods.size());

  for (int k = 1; k <= options.frames; ++k) {
    LOCUS_ASSIGN_OR_RETURN(core::PreprocessedFrame frame, core::PreprocessFrame(walk.NextFrame()));
    frame_truth.push_back({frame.frame.sensor_in_world, frame.frame.sensor_in_world.inverse()});
    frames.push_back(std::make_unique<core::PreprocessedFrame>(std::move(frame)));
    if (k < options.first_request || (k - options.first_request) % options.request_every != 0) {
      continue;
    }
    std::vector<const core::PreprocessedFrame*> newest_first;
    std::vector<FrameTruth> truth_newest_first;
    for (int j = k - 1; j >= 0; --j) {
      newest_first.push_back(frames[j].get());
      truth_newest_first.push_back(frame_truth[j]);
    }
    const core::Pose3 body = frames.back()->frame.robot.body_in_world;

    // The scored requests: the region and the footholds, WORLD frame.
    struct Request {
      core::MapSpec spec;
      bool foothold;
    };
    std::vector<Request> requests;
    {
      core::MapSpec spec;
      spec.polygon = BodyRectangle(body, options.region_ahead_m,
                                   options.region_ahead_m + options.region_length_m,
                                   -0.5 * options.region_width_m, 0.5 * options.region_width_m);
      spec.resolution_m = options.region_resolution_m;
      requests.push_back({spec, false});
    }
    for (const Eigen::Vector2d& foot : options.footholds_body_m) {
      core::MapSpec spec;
      const double h = 0.5 * kFootholdSideM;
      spec.polygon = BodyRectangle(body, foot.x() - h, foot.x() + h, foot.y() - h, foot.y() + h);
      spec.resolution_m = kFootholdResolutionM;
      requests.push_back({spec, true});
    }
    for (const Request& request : requests) {
      LOCUS_ASSIGN_OR_RETURN(
          const core::GridGeometry grid,
          core::GridCoveringPolygon(request.spec.polygon, request.spec.resolution_m, 16'000'000));
      const RequestTruth truth = ComputeRequestTruth(
          grid, request.spec.polygon, oracle, truth_newest_first,
          walk.scanner().effective_max_range_m(), options.discontinuity_jump_m, options.threads);
      for (std::size_t m = 0; m < options.methods.size(); ++m) {
        LOCUS_ASSIGN_OR_RETURN(const core::ElevationMap map,
                               BuildMap(options.methods[m], request.spec, newest_first));
        Metrics scored;
        ScoreMap(map, truth, options.noise_sigma_m, scored);
        calibration_by_frames[m][k].Add(scored.calibration);
        metrics[m].Add(scored);
        ++metrics[m].maps;
        if (request.foothold) {
          ++metrics[m].foothold_maps;
          metrics[m].compute_ms_foothold += map.stats.compute_ms;
        } else {
          ++metrics[m].region_maps;
          metrics[m].compute_ms_region += map.stats.compute_ms;
        }
      }
    }

    // Agreement: the last rounds only (the 2 cm maps are the costly ones).
    const int last_round_frame = options.first_request + (options.frames - options.first_request) /
                                                             options.request_every *
                                                             options.request_every;
    if (k <= last_round_frame - options.agreement_rounds * options.request_every) continue;
    const Eigen::Vector3d centre =
        body * Eigen::Vector3d(options.region_ahead_m + 0.5 * options.region_length_m, 0.0, 0.0);
    const double half = 0.5 * options.agreement_side_m;
    const double x0 = SnapTo(centre.x() - half, kCoarseM), y0 = SnapTo(centre.y() - half, kCoarseM);
    const double x1 = x0 + options.agreement_side_m, y1 = y0 + options.agreement_side_m;
    core::MapSpec world_spec;
    world_spec.polygon.vertices_m = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
    world_spec.resolution_m = kCoarseM;
    core::MapSpec fine_spec = world_spec;
    fine_spec.resolution_m = kFineM;
    // BODY_AT a future body pose: 2 m further along, yawed 90 degrees, its
    // x-y on the 10 cm lattice so the cell centres coincide with WORLD's.
    const Eigen::Vector3d future = body * Eigen::Vector3d(2.0, 0.0, 0.0);
    const core::Pose3 body_at = core::PoseFromTranslationRpy(
        Eigen::Vector3d(SnapTo(future.x(), kCoarseM), SnapTo(future.y(), kCoarseM), future.z()),
        0.0, 0.0, 0.5 * std::numbers::pi);
    core::MapSpec body_spec = world_spec;
    body_spec.map_in_world = body_at;
    body_spec.polygon.vertices_m.clear();
    for (const Eigen::Vector2d& v : world_spec.polygon.vertices_m) {
      body_spec.polygon.vertices_m.push_back(
          (body_at.inverse() * Eigen::Vector3d(v.x(), v.y(), 0.0)).head<2>());
    }
    for (std::size_t m = 0; m < options.methods.size(); ++m) {
      if (options.methods[m] == Method::kBaseline) continue;  // bins, not points: not comparable
      LOCUS_ASSIGN_OR_RETURN(const core::ElevationMap world_map,
                             BuildMap(options.methods[m], world_spec, newest_first));
      LOCUS_ASSIGN_OR_RETURN(const core::ElevationMap fine_map,
                             BuildMap(options.methods[m], fine_spec, newest_first));
      LOCUS_ASSIGN_OR_RETURN(const core::ElevationMap body_map,
                             BuildMap(options.methods[m], body_spec, newest_first));
      ScoreAgreement(world_map, fine_map, metrics[m]);
      ScoreAgreement(world_map, body_map, metrics[m]);
    }
  }

  std::vector<EvalRow> rows;
  for (std::size_t m = 0; m < options.methods.size(); ++m) {
    rows.push_back({scenario.name, options.noise_sigma_m, options.methods[m], metrics[m],
                    calibration_by_frames[m]});
  }
  return rows;
}

absl::StatusOr<std::vector<EvalRow>> RunLocusWalkOf25Frames(const EvalScenario& scenario,
                                                            double noise_sigma_m) {
  EvalOptions options;
  options.frames = 25;
  options.noise_sigma_m = noise_sigma_m;
  options.agreement_rounds = 0;
  options.methods = {Method::kLocusNewest, Method::kLocusFused};
  return RunEvaluation(scenario, options);
}

std::vector<TargetCheck> CheckTargets(const EvalRow& row, const EvalRow* newest) {
  const Metrics& m = row.metrics;
  const bool locus = row.method != Method::kBaseline;
  std::vector<TargetCheck> checks;
  // A share over no cells (no occlusion on gentle terrain) is not judged.
  const auto add = [&checks, locus](std::string name, std::string measured, bool pass,
                                    bool applicable = true) {
    if (measured.find("nan") != std::string::npos) {
      measured = "n/a (no cells)";
      applicable = false;
    }
    checks.push_back({std::move(name), std::move(measured), applicable && locus, pass});
  };
  const double rms = m.RmsM();
  if (row.noise_sigma_m == 0.0) {
    add("RMS <= 2 cm (noise 0)", absl::StrFormat("%.4f m", rms), rms <= 0.02);
  } else if (row.method == Method::kLocusFused && newest != nullptr) {
    // Issue 4 asks 30% at the paper's 10 cm; at lower noise the fits' model
    // error, which fusing does not average, is a larger share.
    const double gain = row.noise_sigma_m >= kPaperNoiseM ? 0.7 : 1.0;
    const double newest_rms = newest->metrics.RmsM();
    add(absl::StrFormat("fused RMS <= %.1f x newest", gain),
        absl::StrFormat("%.4f m vs %.4f m (%.0f%% lower)", rms, newest_rms,
                        100.0 * (1.0 - rms / newest_rms)),
        rms <= gain * newest_rms);
  } else {
    add("RMS <= 10 cm (noise > 0)", absl::StrFormat("%.4f m", rms), rms <= 0.10,
        row.method == Method::kLocusNewest);
  }
  for (const int frames : kCalibrationFrames) {
    const auto it = row.calibration_by_frames.find(frames);
    if (it == row.calibration_by_frames.end()) continue;
    const Calibration& c = it->second;
    add(absl::StrFormat("%d frames: <= %.0f%% beyond 2 sd", frames, 100 * kMaxShareBeyond2Sd),
        absl::StrFormat("%.2f%% of %d", 100.0 * c.ShareBeyond(2), c.known),
        c.ShareBeyond(2) <= kMaxShareBeyond2Sd);
    add(absl::StrFormat("%d frames: <= %.0f%% beyond 3 sd", frames, 100 * kMaxShareBeyond3Sd),
        absl::StrFormat("%.2f%% of %d", 100.0 * c.ShareBeyond(3), c.known),
        c.ShareBeyond(3) <= kMaxShareBeyond3Sd);
  }
  add("coverage >= 95%", absl::StrFormat("%.2f%%", 100.0 * m.Coverage()), m.Coverage() >= 0.95);
  add("false KNOWN <= 1%", absl::StrFormat("%.2f%%", 100.0 * m.FalseKnownShare()),
      m.FalseKnownShare() <= 0.01);
  add(absl::StrFormat("upper bounds >= %.1f%%", 100 * kMinBoundValidShare),
      absl::StrFormat("%.2f%%", 100.0 * m.BoundValidShare()),
      m.BoundValidShare() >= kMinBoundValidShare);
  add(absl::StrFormat("one surface OCCLUDED <= %.0f%%", 100 * kMaxOneSurfaceOccludedShare),
      absl::StrFormat("%.2f%% of %d", 100.0 * m.OneSurfaceOccludedShare(), m.one_surface),
      m.OneSurfaceOccludedShare() <= kMaxOneSurfaceOccludedShare);
  add(absl::StrFormat("hidden KNOWN <= %.1f%%", 100 * kMaxHiddenKnownShare),
      absl::StrFormat("%.2f%% of %d", 100.0 * m.HiddenKnownShare(), m.truly_occluded),
      m.HiddenKnownShare() <= kMaxHiddenKnownShare);
  add("frames/resolutions agree >= 99%", absl::StrFormat("%.2f%%", 100.0 * m.AgreementShare()),
      m.AgreementShare() >= kAgreementTarget);
  return checks;
}

std::string FormatTable(const std::vector<EvalRow>& rows) {
  std::string out = absl::StrFormat(
      "%-16s %5s %-15s | %8s %7s %7s | %7s %8s | %7s %7s | %8s %7s %6s | %8s %7s | %8s %7s | %8s "
      "%8s\n",
      "scenario", "noise", "method", "RMS_m", "scored", "excl", "cover%", "seen", "1sOCC%", "1surf",
      "falseK%", "occl_K", "occl", "bounds%", "OCCL", "agree%", "points", "ms/foot", "ms/region");
  for (const EvalRow& row : rows) {
    const Metrics& m = row.metrics;
    out += absl::StrFormat(
        "%-16s %5.2f %-15s | %8.4f %7d %7d | %7.2f %8d | %7.2f %7d | %8.3f %7d %6d | %8.2f %7d | "
        "%8.2f %7d | %8.2f %8.2f\n",
        row.scenario, row.noise_sigma_m, MethodName(row.method), m.RmsM(), m.known_scored,
        m.known_excluded, 100.0 * m.Coverage(), m.truly_seen, 100.0 * m.OneSurfaceOccludedShare(),
        m.one_surface, 100.0 * m.FalseKnownShare(), m.truly_occluded_known, m.truly_occluded,
        100.0 * m.BoundValidShare(), m.occluded, 100.0 * m.AgreementShare(), m.agreement_points,
        m.MsPerFoothold(), m.MsPerRegion());
  }
  out += "\nTargets (issue 4; Locus rows only, the baseline is shown for comparison):\n";
  for (const EvalRow& row : rows) {
    if (row.method == Method::kBaseline) continue;
    const EvalRow* newest = nullptr;
    for (const EvalRow& other : rows) {
      if (other.scenario == row.scenario && other.noise_sigma_m == row.noise_sigma_m &&
          other.method == Method::kLocusNewest) {
        newest = &other;
      }
    }
    for (const TargetCheck& check : CheckTargets(row, newest)) {
      const bool no_cells = check.measured.rfind("n/a", 0) == 0;
      if (!check.applicable && !no_cells) continue;
      out += absl::StrFormat("  %-16s noise %.2f %-13s %-32s %-36s %s\n", row.scenario,
                             row.noise_sigma_m, MethodName(row.method), check.name, check.measured,
                             no_cells     ? "-"
                             : check.pass ? "PASS"
                                          : "FAIL");
    }
  }
  return out;
}

std::string FormatCalibrationTable(const std::vector<EvalRow>& rows) {
  std::string out = absl::StrFormat("%-16s %5s %-15s %6s | %8s | %7s %7s %7s | %7s %7s %7s\n",
                                    "scenario", "noise", "method", "frames", "known", ">1sd%",
                                    ">2sd%", ">3sd%", "all>1%", "all>2%", "all>3%");
  const auto line = [&out](const EvalRow& row, const std::string& frames, const Calibration& c,
                           const Calibration* all) {
    out += absl::StrFormat("%-16s %5.2f %-15s %6s | %8d | %7.2f %7.2f %7.2f", row.scenario,
                           row.noise_sigma_m, MethodName(row.method), frames, c.known,
                           100.0 * c.ShareBeyond(1), 100.0 * c.ShareBeyond(2),
                           100.0 * c.ShareBeyond(3));
    if (all != nullptr) {
      out += absl::StrFormat(" | %7.2f %7.2f %7.2f", 100.0 * all->ShareBeyond(1),
                             100.0 * all->ShareBeyond(2), 100.0 * all->ShareBeyond(3));
    }
    out += "\n";
  };
  for (const EvalRow& row : rows) {
    if (row.method == Method::kBaseline) continue;
    for (const auto& [frames, calibration] : row.calibration_by_frames) {
      line(row, absl::StrCat(frames), calibration, nullptr);
    }
    line(row, "all", row.metrics.calibration, &row.metrics.calibration_all);
  }
  return out;
}

}  // namespace locus::eval
