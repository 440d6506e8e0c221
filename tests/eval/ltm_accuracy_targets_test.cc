// The Local Terrain Mapper against the simulator's ground truth, at the
// targets of issue 4 (thresholds exactly as the issue states them), over the
// evaluation program's 30-frame walk with map rounds after every 5th frame: a
// 6 m x 6 m region at 5 cm and two 1 m^2 footholds at 2.5 cm (WORLD), from
// every frame so far; agreement on the last two rounds.
// One test per scenario and noise level; the figures are printed. The real
// DEMs (../shared/data, 2 m pixels read as 0.2 m, heights x 0.1) are tested
// only when that folder exists.

#include <cstdio>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/eval/ltm_evaluation.h"
#include "tests/support/status_matchers.h"

namespace locus::eval {
namespace {

using ::locus::testing::IsOk;

// The evaluation program's walk (30 frames, rounds every 5), without the
// baseline: about 10-15 s per test on 2 cores.
EvalOptions CiOptions(double noise_sigma_m) {
  EvalOptions options;
  options.noise_sigma_m = noise_sigma_m;
  options.methods = {Method::kLocusNewest, Method::kLocusFused};
  return options;
}

const Metrics& RowOf(const std::vector<EvalRow>& rows, Method method) {
  for (const EvalRow& row : rows) {
    if (row.method == method) return row.metrics;
  }
  static const Metrics kNone;
  ADD_FAILURE() << "no row for " << MethodName(method);
  return kNone;
}

// The targets every Locus row must meet at either noise level.
// `occlusion`: the terrain hides some ground (the obstacle course), so the
// false-KNOWN and bound targets must have cells to judge.
void ExpectCommonTargets(const Metrics& m, const char* method, bool occlusion) {
  SCOPED_TRACE(method);
  if (occlusion) {
    EXPECT_GT(m.truly_occluded, 500);
    EXPECT_GT(m.occluded, 500);
  }
  EXPECT_GT(m.truly_seen, 10'000) << "too few truly seen cells to judge coverage";
  EXPECT_GE(m.Coverage(), 0.95) << "coverage: " << m.truly_seen_known << " of " << m.truly_seen
                                << " truly seen cells KNOWN";
  if (m.truly_occluded > 0) {
    EXPECT_LE(m.FalseKnownShare(), 0.01)
        << "false KNOWN: " << m.false_known << " of " << m.truly_occluded
        << " truly occluded cells KNOWN beyond 3 stddev (" << m.truly_occluded_known << " KNOWN)";
  }
  if (m.occluded > 0) {
    EXPECT_GE(m.BoundValidShare(), 0.99)
        << "upper bounds: " << m.bounds_valid << " of " << m.occluded << " valid";
  }
  EXPECT_GT(m.agreement_points, 1000);
  EXPECT_GE(m.AgreementShare(), kAgreementTarget)
      << "agreement: " << m.agreeing << " of " << m.agreement_points
      << " coincident points (WORLD 10 cm vs WORLD 2 cm and BODY_AT 10 cm)";
}

void ExpectNoiseZeroTargets(const EvalScenario& scenario, bool occlusion) {
  absl::StatusOr<std::vector<EvalRow>> rows = RunEvaluation(scenario, CiOptions(0.0));
  ASSERT_THAT(rows, IsOk());
  std::fputs(FormatTable(*rows).c_str(), stdout);
  for (const Method method : {Method::kLocusNewest, Method::kLocusFused}) {
    const Metrics& m = RowOf(*rows, method);
    EXPECT_LE(m.RmsM(), 0.02) << MethodName(method) << ": RMS over " << m.known_scored
                              << " KNOWN cells (" << m.known_excluded << " excluded)";
    EXPECT_LT(m.known_excluded, 0.1 * m.known_scored) << MethodName(method);
    ExpectCommonTargets(m, MethodName(method), occlusion);
  }
}

void ExpectNoiseTenCmTargets(const EvalScenario& scenario, bool occlusion) {
  absl::StatusOr<std::vector<EvalRow>> rows = RunEvaluation(scenario, CiOptions(0.10));
  ASSERT_THAT(rows, IsOk());
  std::fputs(FormatTable(*rows).c_str(), stdout);
  const Metrics& newest = RowOf(*rows, Method::kLocusNewest);
  const Metrics& fused = RowOf(*rows, Method::kLocusFused);
  EXPECT_LE(newest.RmsM(), 0.10) << "newest RMS over " << newest.known_scored << " KNOWN cells";
  EXPECT_LE(fused.RmsM(), 0.7 * newest.RmsM())
      << "fused RMS " << fused.RmsM() << " m vs newest " << newest.RmsM() << " m";
  ExpectCommonTargets(newest, "locus-newest", occlusion);
  ExpectCommonTargets(fused, "locus-fused", occlusion);
}

TEST(LtmTargetsObstacleCourse, NoiseZeroMeetsRmsCoverageFalseKnownBoundsAndAgreement) {
  ExpectNoiseZeroTargets(ObstacleCourseScenario(7), true);
}

TEST(LtmTargetsObstacleCourse, NoiseTenCmMeetsRmsFusionGainCoverageFalseKnownBoundsAndAgreement) {
  ExpectNoiseTenCmTargets(ObstacleCourseScenario(7), true);
}

TEST(LtmTargetsRollingField, NoiseZeroMeetsRmsCoverageFalseKnownBoundsAndAgreement) {
  ExpectNoiseZeroTargets(RollingFieldScenario(7), false);
}

TEST(LtmTargetsRollingField, NoiseTenCmMeetsRmsFusionGainCoverageFalseKnownBoundsAndAgreement) {
  ExpectNoiseTenCmTargets(RollingFieldScenario(7), false);
}

#ifdef LOCUS_SHARED_DATA_DIR
absl::StatusOr<EvalScenario> Hinwil() {
  return HinwilDemScenario(std::string(LOCUS_SHARED_DATA_DIR) + "/dem/swiss_hinwil_2m.tif");
}

TEST(LtmTargetsHinwilDem, NoiseZeroMeetsRmsCoverageFalseKnownBoundsAndAgreement) {
  absl::StatusOr<EvalScenario> scenario = Hinwil();
  ASSERT_THAT(scenario, IsOk());
  ExpectNoiseZeroTargets(*scenario, false);
}

TEST(LtmTargetsHinwilDem, NoiseTenCmMeetsRmsFusionGainCoverageFalseKnownBoundsAndAgreement) {
  absl::StatusOr<EvalScenario> scenario = Hinwil();
  ASSERT_THAT(scenario, IsOk());
  ExpectNoiseTenCmTargets(*scenario, false);
}

absl::StatusOr<EvalScenario> Leonhardstrasse() {
  return LeonhardstrasseDemScenario(std::string(LOCUS_SHARED_DATA_DIR) +
                                    "/dem/swiss_leonhardstrasse_2m_dsm.tif");
}

TEST(LtmTargetsLeonhardstrasseDsm, NoiseZeroMeetsRmsCoverageFalseKnownBoundsAndAgreement) {
  absl::StatusOr<EvalScenario> scenario = Leonhardstrasse();
  ASSERT_THAT(scenario, IsOk());
  ExpectNoiseZeroTargets(*scenario, true);
}

TEST(LtmTargetsLeonhardstrasseDsm,
     NoiseTenCmMeetsRmsFusionGainCoverageFalseKnownBoundsAndAgreement) {
  absl::StatusOr<EvalScenario> scenario = Leonhardstrasse();
  ASSERT_THAT(scenario, IsOk());
  ExpectNoiseTenCmTargets(*scenario, true);
}
#endif

}  // namespace
}  // namespace locus::eval
