#ifndef LOCUS_TESTS_EVAL_LTM_EVALUATION_H_
#define LOCUS_TESTS_EVAL_LTM_EVALUATION_H_

// Measuring the Local Terrain Mapper against the simulator's ground truth
// (issue 4, "Accuracy"): a simulated walk, map requests along it, and per
// map the RMS error of KNOWN cells, coverage of truly seen cells, false
// KNOWN in truly occluded cells, validity of the OCCLUDED upper bounds and
// the agreement of one terrain requested in two frames and at two
// resolutions. The same requests also run the elevation_mapping baseline.

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/grid_geometry.h"
#include "core/locus_solver.h"
#include "sensor_bridge/sim/height_field.h"
#include "sensor_bridge/sim/visibility.h"

namespace locus::eval {

// A terrain with known truth to walk over.
struct EvalScenario {
  std::string name;         // e.g. "obstacle-course"
  std::string description;  // declared rescale etc., printed with the figures
  std::shared_ptr<const sim::HeightField> terrain;
};

EvalScenario ObstacleCourseScenario(uint64_t seed);
EvalScenario RollingFieldScenario(uint64_t seed);
// swiss_hinwil_2m.tif (2 m pixels) read as 0.2 m pixels, heights x 0.1,
// the walk starting 20 m west of the raster centre. NOT_FOUND /
// INVALID_ARGUMENT naming the file when it cannot be read.
absl::StatusOr<EvalScenario> HinwilDemScenario(const std::string& path);
// swiss_leonhardstrasse_2m_dsm.tif (a street block whose buildings are
// vertical steps) at the same rescale: 2 m pixels as 0.2 m, heights x 0.1,
// so buildings become 1-3 m blocks; the start 20 m west of the centre.
absl::StatusOr<EvalScenario> LeonhardstrasseDemScenario(const std::string& path);
// Issue 12's breaks of slope: swiss_hinwil_2m.tif as above with heights
// x 0.3 (slopes three times steeper), sim::MakeCreaseField and
// sim::MakeTerracedSlope. (Definitions in eval_scenarios.cc.)
absl::StatusOr<EvalScenario> HinwilSteepDemScenario(const std::string& path);
EvalScenario CreaseFieldScenario(uint64_t seed);
EvalScenario TerracedSlopeScenario();

enum class Method { kLocusNewest, kLocusFused, kBaseline };
const char* MethodName(Method method);

struct EvalOptions {
  int frames = 30;        // frames of the walk
  int request_every = 5;  // a round of requests after every this many frames
  int first_request = 5;  // ... starting after this frame
  double noise_sigma_m = 0.0;
  uint64_t seed = 7;
  // Cells within one cell of a jump above this (metres, between
  // neighbouring cell centres) are left out of the RMS, and counted.
  double discontinuity_jump_m = 0.10;
  // The region request: `region_length_m` long from `region_ahead_m` ahead
  // of the body, `region_width_m` wide, at `region_resolution_m`.
  double region_ahead_m = 1.5;
  double region_length_m = 6.0;
  double region_width_m = 6.0;
  double region_resolution_m = 0.05;
  // Foothold requests: 1 m x 1 m at 2.5 cm, centred at these body-frame
  // (x, y) positions (metres).
  std::vector<Eigen::Vector2d> footholds_body_m = {{2.5, 1.0}, {4.0, -1.0}};
  // Agreement: at the last `agreement_rounds` rounds, a square of this side
  // in the region is requested in WORLD at 10 cm and at 2 cm and in BODY_AT
  // a future body pose (yawed 90 degrees, on the 10 cm lattice) at 10 cm.
  int agreement_rounds = 2;
  double agreement_side_m = 4.0;
  std::vector<Method> methods = {Method::kLocusNewest, Method::kLocusFused, Method::kBaseline};
  int threads = 2;  // for the ground truth (visibility ray casts)
};

// How honest KNOWN cells' stddevs are: of the KNOWN cells scored, those
// whose |error| exceeds 1, 2 and 3 stddevs (a Gaussian: 31.7%, 4.55%, 0.27%).
struct Calibration {
  int64_t known = 0;
  std::array<int64_t, 3> beyond = {};  // beyond[k]: |error| > (k + 1) stddev

  void Add(const Calibration& other);
  // The share of `known` beyond `sigmas` (1, 2 or 3) stddevs; NaN for none.
  double ShareBeyond(int sigmas) const;
};

// Counts behind each figure, summed over the maps of a run.
struct Metrics {
  int maps = 0;
  double compute_ms_foothold = 0.0;  // summed over foothold maps
  int foothold_maps = 0;
  double compute_ms_region = 0.0;  // summed over region maps
  int region_maps = 0;
  // RMS over KNOWN cells away from discontinuities.
  int64_t known_scored = 0;
  int64_t known_excluded = 0;  // KNOWN cells within one cell of a discontinuity
  double sum_sq_error_m2 = 0.0;
  // Coverage: cells some examined frame truly sees, and those KNOWN.
  int64_t truly_seen = 0;
  int64_t truly_seen_known = 0;
  // Issue 12: cells seen across one continuous surface, and those OCCLUDED.
  int64_t one_surface = 0;
  int64_t one_surface_occluded = 0;
  // False KNOWN: cells in some examined frame's view but seen by none, and
  // those KNOWN with |error| > 3 stddev.
  int64_t truly_occluded = 0;
  int64_t truly_occluded_known = 0;
  int64_t false_known = 0;
  // Upper bounds: OCCLUDED cells, and those whose true height is at most
  // upper bound + 3 sigma_r |ray_z| (noise 0: + 1 cm).
  int64_t occluded = 0;
  int64_t bounds_valid = 0;
  // Agreement: coincident points KNOWN in both maps of a pair, and those
  // within sqrt(s1^2 + s2^2); points KNOWN in exactly one of the pair.
  int64_t agreement_points = 0;
  int64_t agreeing = 0;
  int64_t agreement_label_mismatch = 0;
  // Calibration over the KNOWN cells of the RMS (away from discontinuities),
  // and over every KNOWN cell.
  Calibration calibration;
  Calibration calibration_all;

  void Add(const Metrics& other);
  double RmsM() const;
  double Coverage() const;
  double FalseKnownShare() const;
  double OneSurfaceOccludedShare() const;
  // KNOWN share of truly occluded cells, whatever their error.
  double HiddenKnownShare() const;
  double BoundValidShare() const;
  double AgreementShare() const;
  double MsPerFoothold() const;
  double MsPerRegion() const;
};

struct EvalRow {
  std::string scenario;
  double noise_sigma_m = 0.0;
  Method method = Method::kLocusNewest;
  Metrics metrics;
  // The scored maps' calibration per round, by the frames the round had.
  std::map<int, Calibration> calibration_by_frames;
};

// The truth of one request's grid (WORLD frame): per cell the true height,
// whether some examined frame sees it, whether it is in some examined
// frame's view, and the largest |ray_z| over the frames that have it in view.
struct RequestTruth {
  core::GridGeometry grid;
  std::vector<uint8_t> inside;
  std::vector<double> height_m;
  std::vector<uint8_t> seen;
  // Seen by some examined frame whose four pixels around the cell see one
  // continuous surface (QuadSeesOneSurface): such a cell is no occlusion.
  std::vector<uint8_t> seen_one_surface;
  std::vector<uint8_t> in_view;
  std::vector<float> max_abs_ray_z;
  std::vector<uint8_t> near_discontinuity;
};

struct FrameTruth {
  core::Pose3 sensor_in_world;
  core::Pose3 world_in_sensor;
};

// The truth of `grid` (cells inside `polygon`) for the frames given, by the
// visibility oracle's ray casts on `threads` threads; cells within one cell
// of a jump above `jump_m` are marked near_discontinuity.
RequestTruth ComputeRequestTruth(const core::GridGeometry& grid, const core::Polygon2& polygon,
                                 const sim::VisibilityOracle& oracle,
                                 const std::vector<FrameTruth>& frames_newest_first,
                                 double max_range_m, double jump_m, int threads);

// Adds `map`'s figures against `truth` (same grid) to `metrics`: RMS,
// coverage, false KNOWN and upper-bound validity (noise_sigma_m sets the
// bounds' slack).
void ScoreMap(const core::ElevationMap& map, const RequestTruth& truth, double noise_sigma_m,
              Metrics& metrics);

// Walks `scenario` (default walk from the origin heading +x, seeded),
// preprocesses every frame and, after each round's frame, requests the
// region and footholds (WORLD frame) from all frames so far, newest first,
// with every method; scores them against the truth. One row per method.
// Errors from preprocessing or solving are returned.
absl::StatusOr<std::vector<EvalRow>> RunEvaluation(const EvalScenario& scenario,
                                                   const EvalOptions& options);

// Issue 12's test runs: RunEvaluation over a 25-frame walk (rounds after
// 5, 10, ... 25 frames) at `noise_sigma_m`, Locus newest and fused only,
// no agreement maps.
absl::StatusOr<std::vector<EvalRow>> RunLocusWalkOf25Frames(const EvalScenario& scenario,
                                                            double noise_sigma_m);

// The targets as judged for one row (Locus rows only: the
// baseline's checks are not applicable). A share over no cells (e.g. no
// occlusion on gentle terrain) reads "n/a (no cells)" and is not applicable.
// `newest` is the row of kLocusNewest on the same requests, for the fused
// target.
struct TargetCheck {
  std::string name;
  std::string measured;
  bool applicable = true;
  bool pass = false;
};
std::vector<TargetCheck> CheckTargets(const EvalRow& row, const EvalRow* newest);

// The table: one line per row, measured figures and PASS/FAIL per target.
std::string FormatTable(const std::vector<EvalRow>& rows);

// The calibration table: per row and round (frames so far), the share of
// KNOWN cells beyond 1, 2 and 3 stddevs of the truth.
std::string FormatCalibrationTable(const std::vector<EvalRow>& rows);

// Issue 12's breaks of slope: at most this share of the cells seen across
// one continuous surface OCCLUDED, of the truly occluded cells KNOWN, and at
// least this share of OCCLUDED cells' bounds valid.
inline constexpr double kMaxOneSurfaceOccludedShare = 0.02;
inline constexpr double kMaxHiddenKnownShare = 0.005;
inline constexpr double kMinBoundValidShare = 0.995;

// Calibration (issue 12): in the rounds with these many frames, at most
// these shares of the scored KNOWN cells lie beyond 2 and 3 stddevs of the
// truth (a Gaussian: 4.55% and 0.27%).
inline constexpr int kCalibrationFrames[] = {5, 25};
inline constexpr double kMaxShareBeyond2Sd = 0.10;
inline constexpr double kMaxShareBeyond3Sd = 0.01;

// Agreement at or above this share of coincident points counts as agreeing
// (the issue gives no share; every point should agree).
inline constexpr double kAgreementTarget = 0.99;

}  // namespace locus::eval

#endif  // LOCUS_TESTS_EVAL_LTM_EVALUATION_H_
