// Issue 12, point 2: seen ground at a break of slope stays seen. On terrain
// whose slope breaks (a crease field of ridges and valleys, a terraced
// slope; the real DEMs too when ../shared/data exists: the Leonhardstrasse
// DSM and Hinwil read three times steeper), over the evaluation walk at range
// noise 0 and 10 cm, both policies:
//  * of the cells some frame sees across one continuous surface (its four
//    pixels around the cell, judged from the simulator's truth), at most 2%
//    OCCLUDED (before the range-edge peak test: 2.8% on the crease field);
//  * of the truly hidden cells at most 0.5% KNOWN;
//  * at least 99.5% of OCCLUDED cells' upper bounds hold.
// At 2 cm of noise the crease field over locus_ltm_eval's walk (30 frames),
// the eval's target line: 2.36% of one-surface cells OCCLUDED before noisy
// frames fitted through a gap right above the crossing (FitBelowGap in
// core/locus_solver/line_search.cc; such gaps are mostly grazing ground the
// spread test refused), 1.93% after. Over the 25-frame walk it is 2.51% ->
// 2.07%, still above the target: issue 12 keeps it open.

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

void ExpectSeenGroundKept(const absl::StatusOr<std::vector<EvalRow>>& rows) {
  ASSERT_THAT(rows, IsOk());
  std::fputs(FormatTable(*rows).c_str(), stdout);
  for (const EvalRow& row : *rows) {
    SCOPED_TRACE(MethodName(row.method));
    const Metrics& m = row.metrics;
    EXPECT_GT(m.one_surface, 10'000) << "too few cells seen across one surface to judge";
    EXPECT_LE(m.OneSurfaceOccludedShare(), kMaxOneSurfaceOccludedShare)
        << m.one_surface_occluded << " of " << m.one_surface << " OCCLUDED";
    if (m.truly_occluded > 0) {
      EXPECT_LE(m.HiddenKnownShare(), kMaxHiddenKnownShare)
          << m.truly_occluded_known << " of " << m.truly_occluded << " KNOWN";
    }
    if (m.occluded > 0) {
      EXPECT_GE(m.BoundValidShare(), kMinBoundValidShare)
          << m.bounds_valid << " of " << m.occluded << " valid";
    }
  }
}

void ExpectSeenGroundKept(const EvalScenario& scenario, double noise_sigma_m) {
  ExpectSeenGroundKept(RunLocusWalkOf25Frames(scenario, noise_sigma_m));
}

TEST(LtmSlopeBreaksAt2cm, CreaseFieldOverTheEvalWalkKeepsSeenGround) {
  EvalOptions options;  // locus_ltm_eval's walk: 30 frames
  options.noise_sigma_m = 0.02;
  options.agreement_rounds = 0;
  options.methods = {Method::kLocusNewest, Method::kLocusFused};
  ExpectSeenGroundKept(RunEvaluation(CreaseFieldScenario(7), options));
}

class LtmSlopeBreaks : public ::testing::TestWithParam<double> {};

TEST_P(LtmSlopeBreaks, CreaseFieldKeepsSeenGround) {
  ExpectSeenGroundKept(CreaseFieldScenario(7), GetParam());
}

TEST_P(LtmSlopeBreaks, TerracedSlopeKeepsSeenGround) {
  ExpectSeenGroundKept(TerracedSlopeScenario(), GetParam());
}

#ifdef LOCUS_SHARED_DATA_DIR
TEST_P(LtmSlopeBreaks, LeonhardstrasseDsmKeepsSeenGround) {
  absl::StatusOr<EvalScenario> scenario = LeonhardstrasseDemScenario(
      std::string(LOCUS_SHARED_DATA_DIR) + "/dem/swiss_leonhardstrasse_2m_dsm.tif");
  ASSERT_THAT(scenario, IsOk());
  ExpectSeenGroundKept(*scenario, GetParam());
}

TEST_P(LtmSlopeBreaks, SteepHinwilDemKeepsSeenGround) {
  absl::StatusOr<EvalScenario> scenario =
      HinwilSteepDemScenario(std::string(LOCUS_SHARED_DATA_DIR) + "/dem/swiss_hinwil_2m.tif");
  ASSERT_THAT(scenario, IsOk());
  ExpectSeenGroundKept(*scenario, GetParam());
}
#endif

INSTANTIATE_TEST_SUITE_P(RangeNoise, LtmSlopeBreaks, ::testing::Values(0.0, 0.10),
                         [](const ::testing::TestParamInfo<double>& info) {
                           return info.param == 0.0 ? std::string("Noise0")
                                                    : std::string("Noise10cm");
                         });

}  // namespace
}  // namespace locus::eval
