// Issue 12: the KNOWN cells' stddevs are honest under both policies. On the
// simulator's generated terrains (truth known), in the map rounds after 5
// and after 25 frames of the evaluation walk and at range noise 0, 2 cm and
// 10 cm, at most 1% of the scored KNOWN cells lie beyond 3 stddevs of the
// truth and at most 10% beyond 2 (a Gaussian: 0.27% and 4.55%). Before the
// fix the fused policy had 24-36% beyond 3 stddevs at 2 cm. When
// ../shared/data exists, Hinwil read three times steeper too: there the
// frames' fits share most of their error (their windows span the same
// ground along the walk's heading), and before the fused policy took that
// share as shared (cell_fusion.h) it had 16-17% of its KNOWN cells beyond 2
// stddevs and 4.7-4.9% beyond 3 after 25 frames at 2 cm.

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

class LtmCalibration : public ::testing::TestWithParam<double> {};

void ExpectCalibrated(const EvalScenario& scenario, double noise_sigma_m) {
  absl::StatusOr<std::vector<EvalRow>> rows = RunLocusWalkOf25Frames(scenario, noise_sigma_m);
  ASSERT_THAT(rows, IsOk());
  std::fputs(FormatCalibrationTable(*rows).c_str(), stdout);
  for (const EvalRow& row : *rows) {
    for (const int frames : kCalibrationFrames) {
      SCOPED_TRACE(::testing::Message() << MethodName(row.method) << ", " << frames << " frames");
      const auto it = row.calibration_by_frames.find(frames);
      ASSERT_NE(it, row.calibration_by_frames.end());
      const Calibration& c = it->second;
      EXPECT_GT(c.known, 10'000) << "too few KNOWN cells to judge";
      EXPECT_LE(c.ShareBeyond(2), kMaxShareBeyond2Sd) << c.beyond[1] << " of " << c.known;
      EXPECT_LE(c.ShareBeyond(3), kMaxShareBeyond3Sd) << c.beyond[2] << " of " << c.known;
    }
  }
}

TEST_P(LtmCalibration, ObstacleCourseStddevsHoldTheTruthUnderBothPolicies) {
  ExpectCalibrated(ObstacleCourseScenario(7), GetParam());
}

TEST_P(LtmCalibration, RollingFieldStddevsHoldTheTruthUnderBothPolicies) {
  ExpectCalibrated(RollingFieldScenario(7), GetParam());
}

#ifdef LOCUS_SHARED_DATA_DIR
TEST_P(LtmCalibration, SteepHinwilDemStddevsHoldTheTruthUnderBothPolicies) {
  absl::StatusOr<EvalScenario> scenario =
      HinwilSteepDemScenario(std::string(LOCUS_SHARED_DATA_DIR) + "/dem/swiss_hinwil_2m.tif");
  ASSERT_THAT(scenario, IsOk());
  ExpectCalibrated(*scenario, GetParam());
}
#endif

INSTANTIATE_TEST_SUITE_P(RangeNoise, LtmCalibration, ::testing::Values(0.0, 0.02, 0.10),
                         [](const ::testing::TestParamInfo<double>& info) {
                           return info.param == 0.0    ? std::string("Noise0")
                                  : info.param == 0.02 ? std::string("Noise2cm")
                                                       : std::string("Noise10cm");
                         });

}  // namespace
}  // namespace locus::eval
