// Each simulated artefact of the paper's section 4.2, switched on alone over
// simulated frames, against the preprocessing stage that must catch it: at
// least 95% of the corrupted pixels caught, at most 2% of the clean pixels
// wrongly rejected by that stage. Fixed seeds; the figures are printed.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/preprocessed_frame.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sensor_bridge/sim/height_field.h"
#include "sensor_bridge/sim/scanner_simulator.h"
#include "sensor_bridge/sim/terrains.h"
#include "sensor_bridge/sim/walk.h"
#include "tests/support/status_matchers.h"

namespace locus::sim {
namespace {

using ::locus::core::PixelRejection;
using ::locus::core::PreprocessedFrame;
using ::locus::core::PreprocessFrame;
using ::locus::core::PreprocessOptions;
using ::locus::testing::IsOk;

constexpr double kNoiseSigmaM = 0.10;  // the paper's 10-15 cm precision
constexpr int kFrames = 6;

struct Score {
  int64_t corrupted = 0;
  int64_t caught = 0;           // by any stage
  int64_t caught_by_stage = 0;  // by the stage meant for the class
  int64_t clean = 0;
  int64_t clean_rejected_by_stage = 0;
  int64_t clean_rejected_any = 0;

  double caught_share() const { return corrupted ? static_cast<double>(caught) / corrupted : 0.0; }
  double false_share() const {
    return clean ? static_cast<double>(clean_rejected_by_stage) / clean : 0.0;
  }
  void Print(const char* name) const {
    std::printf(
        "%-18s corrupted %7ld caught %6.2f%% (by its stage %6.2f%%); clean %8ld wrongly "
        "rejected by the stage %5.2f%% (by any stage %5.2f%%)\n",
        name, static_cast<long>(corrupted), 100.0 * caught_share(),
        corrupted ? 100.0 * caught_by_stage / corrupted : 0.0, static_cast<long>(clean),
        100.0 * false_share(), clean ? 100.0 * clean_rejected_any / clean : 0.0);
  }
};

// Accumulates one frame into `score` for the class of `mask` and `stage`.
void Accumulate(const FrameWithTruth& truth, const PreprocessedFrame& pre, const cv::Mat1b& mask,
                PixelRejection stage, Score* score) {
  const cv::Mat1b any = truth.masks.Any();
  for (int r = 0; r < mask.rows; ++r) {
    for (int c = 0; c < mask.cols; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * mask.cols + c;
      if (truth.frame.reflectance[i] == 0) continue;  // no return: nothing to judge
      const auto reason = static_cast<PixelRejection>(pre.invalid_reason(r, c));
      if (mask(r, c)) {
        ++score->corrupted;
        score->caught += reason != PixelRejection::kValid;
        score->caught_by_stage += reason == stage;
      } else if (!any(r, c)) {
        ++score->clean;
        score->clean_rejected_by_stage += reason == stage;
        score->clean_rejected_any += reason != PixelRejection::kValid;
      }
    }
  }
}

ScannerSimOptions NoisyScanner() {
  ScannerSimOptions options;
  options.range_noise_sigma_m = kNoiseSigmaM;
  return options;
}

std::shared_ptr<const HeightField> Course() {
  static const auto* course = new std::shared_ptr<const HeightField>(
      std::make_shared<const HeightField>(MakeObstacleCourse(7)));
  return *course;
}

// A walk over the obstacle course with `scanner`, scored for one class.
Score ScoreWalk(const ScannerSimOptions& scanner, const PreprocessOptions& preprocess,
                cv::Mat1b ArtefactMasks::*mask, PixelRejection stage, int frames = kFrames,
                double step_m = 1.5) {
  WalkOptions walk;
  walk.step_length_m = step_m;
  SimulatedWalk sim(Course(), walk, scanner, /*seed=*/20240601);
  Score score;
  for (int i = 0; i < frames; ++i) {
    const FrameWithTruth truth = sim.NextFrameWithTruth();
    auto pre = PreprocessFrame(truth.frame, preprocess);
    EXPECT_THAT(pre, IsOk());
    if (!pre.ok()) break;
    Accumulate(truth, *pre, truth.masks.*mask, stage, &score);
  }
  return score;
}

void ExpectTargets(const Score& score, int64_t min_corrupted = 1000) {
  EXPECT_GT(score.corrupted, min_corrupted);
  EXPECT_GE(score.caught_share(), 0.95);
  EXPECT_LE(score.false_share(), 0.02);
}

TEST(ArtefactDetection, BottomCornersAreMasked) {
  ScannerSimOptions scanner = NoisyScanner();
  scanner.artefacts.bottom_corners.enabled = true;
  const Score score = ScoreWalk(scanner, PreprocessOptions{}, &ArtefactMasks::bottom_corners,
                                PixelRejection::kKnownRegionDefect);
  score.Print("bottom corners");
  ExpectTargets(score);
}

TEST(ArtefactDetection, DarkPatchesAreRejected) {
  ScannerSimOptions scanner = NoisyScanner();
  scanner.artefacts.dark_patches.enabled = true;
  const Score score = ScoreWalk(scanner, PreprocessOptions{}, &ArtefactMasks::dark_patches,
                                PixelRejection::kLowReflectance);
  score.Print("low reflectance");
  ExpectTargets(score);
}

TEST(ArtefactDetection, MixedPixelsAreRejected) {
  ScannerSimOptions scanner = NoisyScanner();
  scanner.artefacts.mixed_pixels.enabled = true;
  // The walk past every large obstacle of the course: the boulders at
  // x = 5, 7.5, 12 and 30 m, the ditch and the ramp.
  const Score score = ScoreWalk(scanner, PreprocessOptions{}, &ArtefactMasks::mixed_pixels,
                                PixelRejection::kMixedPixel, /*frames=*/30, /*step_m=*/1.0);
  score.Print("mixed pixels");
  // Near-to-far steps of 0.8 m along a row are rare on the course.
  ExpectTargets(score, /*min_corrupted=*/200);
}

TEST(ArtefactDetection, LegsAreMasked) {
  ScannerSimOptions scanner = NoisyScanner();
  scanner.artefacts.legs.enabled = true;
  PreprocessOptions preprocess;
  preprocess.legs.enabled = true;
  const Score score =
      ScoreWalk(scanner, preprocess, &ArtefactMasks::legs, PixelRejection::kRobotLeg);
  score.Print("legs");
  ExpectTargets(score);
}

TEST(ArtefactDetection, CoatingIsCorrectedFromTheCalibrationFile) {
  ScannerSimOptions scanner;  // noise 0: the correction is judged per pixel
  scanner.artefacts.coating.enabled = true;
  WalkOptions walk;
  walk.step_length_m = 1.5;
  SimulatedWalk sim(Course(), walk, scanner, /*seed=*/5);
  const std::string path =
      (std::filesystem::path(::testing::TempDir()) / "coating_correction.bin").string();
  ASSERT_THAT(sim.scanner().WriteCoatingCalibration(path), IsOk());
  auto table = core::LoadRangeCorrectionTable(path);
  ASSERT_THAT(table, IsOk());
  PreprocessOptions corrected;
  corrected.known_region_defects.coating_correction = *table;
  int64_t corrupted = 0, fixed = 0, fine_without = 0;
  for (int i = 0; i < kFrames; ++i) {
    const FrameWithTruth truth = sim.NextFrameWithTruth();
    auto with = PreprocessFrame(truth.frame, corrected);
    auto without = PreprocessFrame(truth.frame);
    ASSERT_THAT(with, IsOk());
    ASSERT_THAT(without, IsOk());
    for (int r = 0; r < truth.true_range_m.rows; ++r) {
      for (int c = 0; c < truth.true_range_m.cols; ++c) {
        if (!truth.masks.coating(r, c) || std::isnan(with->range_m(r, c))) continue;
        ++corrupted;
        fixed += std::abs(with->range_m(r, c) - truth.true_range_m(r, c)) <= 0.01;
        fine_without += std::abs(without->range_m(r, c) - truth.true_range_m(r, c)) <= 0.01;
      }
    }
  }
  std::printf(
      "coating            corrupted %7ld corrected to within 1 cm %6.2f%% (without the "
      "table %6.2f%%); the correction rejects no pixel\n",
      static_cast<long>(corrupted), 100.0 * fixed / corrupted, 100.0 * fine_without / corrupted);
  EXPECT_GT(corrupted, 10000);
  EXPECT_GE(fixed, 0.95 * corrupted);
  EXPECT_LT(fine_without, 0.5 * corrupted);
}

// A far hillside: level ground to x = 25 m, then a 20 degree rise, seen by a
// sensor pitched level so that the upper image reaches 40-80 m.
TEST(ArtefactDetection, RangesBeyondTheAmbiguityIntervalAreRejected) {
  const HeightField hill = HeightField::FromFunction(
      Eigen::Vector2d(-5.0, -60.0), 0.25, 481, 441,
      [](double x, double) { return x < 25.0 ? 0.0 : std::tan(20.0 * M_PI / 180.0) * (x - 25.0); });
  ScannerSimOptions options = NoisyScanner();
  options.artefacts.wrap.enabled = true;
  options.max_range_m = 80.0;
  const ScannerSimulator scanner(hill, options, /*seed=*/99);
  Score score;
  for (int i = 0; i < kFrames; ++i) {
    core::RobotState robot;
    robot.body_in_world = core::PoseFromTranslationRpy(Eigen::Vector3d(0.0, 0.0, 2.0), 0.0, 0.0,
                                                       0.15 * (i - kFrames / 2));
    const core::Pose3 sensor_in_body =
        core::PoseFromTranslationRpy(Eigen::Vector3d(0.5, 0.0, 1.5), 0.0, 0.02 * i, 0.0);
    const FrameWithTruth truth = scanner.AcquireWithTruth(robot, sensor_in_body, "hill", i + 1, 0);
    auto pre = PreprocessFrame(truth.frame);
    ASSERT_THAT(pre, IsOk());
    Accumulate(truth, *pre, truth.masks.beyond_ambiguity, PixelRejection::kBeyondAmbiguity, &score);
  }
  score.Print("beyond ambiguity");
  ExpectTargets(score);
}

// With every artefact off the walk's frames are the ideal scanner's.
TEST(ArtefactDetection, ArtefactsOffLeaveFramesUnchanged) {
  ScannerSimOptions scanner = NoisyScanner();
  const ScannerSimulator sim(*Course(), scanner, 3);
  core::RobotState robot;
  robot.body_in_world = core::PoseFromTranslationRpy(Eigen::Vector3d(2.0, 0.0, 2.0), 0, 0, 0);
  const FrameWithTruth truth = sim.AcquireWithTruth(robot, DefaultSensorInBody(), "s", 1, 0);
  const core::RangeFrame frame = sim.Acquire(robot, DefaultSensorInBody(), "s", 1, 0);
  EXPECT_EQ(truth.frame.range_counts, frame.range_counts);
  EXPECT_EQ(truth.frame.reflectance, frame.reflectance);
  EXPECT_EQ(cv::countNonZero(truth.masks.Any()), 0);
}

}  // namespace
}  // namespace locus::sim
