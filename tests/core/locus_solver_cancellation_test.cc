// LocusSolverOptions::cancellation stops a map between tiles: Solve returns
// its status after at most one more tile per thread, and a check that always
// says OK leaves the map unchanged.

#include <atomic>
#include <vector>

#include "absl/status/status.h"
#include "core/locus_solver.h"
#include "gtest/gtest.h"
#include "sensor_bridge/sim/walk.h"
#include "tests/support/preprocessed_walk.h"
#include "tests/support/status_matchers.h"

namespace locus::core {
namespace {

using ::locus::testing::AcquireAndPreprocess;
using ::locus::testing::GroundSeenByTenStepWalk;
using ::locus::testing::IsOk;
using ::locus::testing::PreprocessedWalk;
using ::locus::testing::StatusIs;

class LocusSolverCancellation : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    sim::SimulatedWalk walk = sim::MakeScenarioWalk(sim::Scenario::kObstacleCourse, 0.02, 3);
    auto frames = AcquireAndPreprocess(walk, 4);
    ASSERT_THAT(frames, IsOk());
    frames_ = new PreprocessedWalk(*std::move(frames));
  }
  static void TearDownTestSuite() { delete frames_; }

  // 10.5 m x 6 m at 5 cm: 25,200 cells, about 100 tiles.
  static MapSpec Spec() {
    MapSpec spec;
    spec.polygon = GroundSeenByTenStepWalk();
    spec.resolution_m = 0.05;
    return spec;
  }
  static inline PreprocessedWalk* frames_ = nullptr;
};

TEST_F(LocusSolverCancellation, StopsWithinATileOfTheCheckSayingSoOnOneAndTwoThreads) {
  for (const absl::StatusCode code :
       {absl::StatusCode::kCancelled, absl::StatusCode::kDeadlineExceeded}) {
    for (const int threads : {1, 2}) {
      std::atomic<int> checks{0};
      LocusSolverOptions options;
      options.threads = threads;
      options.cancellation = [&checks, code]() {
        return ++checks <= 5 ? absl::OkStatus() : absl::Status(code, "map no longer wanted");
      };
      EXPECT_THAT(LocusSolver(options).Solve(Spec(), frames_->newest_first), StatusIs(code));
      // The sixth check stops its thread; each other thread asks once more at most.
      EXPECT_LE(checks.load(), 6 + threads) << threads << " threads";
    }
  }
}

TEST_F(LocusSolverCancellation, AlwaysWantedLeavesTheMapAsWithoutACheck) {
  std::atomic<int> checks{0};
  LocusSolverOptions checked;
  checked.threads = 1;
  checked.cancellation = [&checks]() {
    ++checks;
    return absl::OkStatus();
  };
  LocusSolverOptions unchecked;
  unchecked.threads = 1;
  auto with_check = LocusSolver(checked).Solve(Spec(), frames_->newest_first);
  auto without = LocusSolver(unchecked).Solve(Spec(), frames_->newest_first);
  ASSERT_THAT(with_check, IsOk());
  ASSERT_THAT(without, IsOk());
  ASSERT_GT(without->stats.cells_known, 1000);
  EXPECT_EQ(with_check->label, without->label);
  EXPECT_EQ(with_check->stats.cells_known, without->stats.cells_known);
  const int tiles = ((without->grid.rows + 15) / 16) * ((without->grid.cols + 15) / 16);
  EXPECT_EQ(checks.load(), 1 + tiles);  // once the grid is laid out, then once a tile
}

}  // namespace
}  // namespace locus::core
