// Every source state store back end keeps what the server saves, and the
// RocksDB and PostgreSQL ones keep it across a reopen (a restarted server).

#include "storage/source_state_store.h"

#include <memory>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "storage/frame_store.h"
#include "tests/storage/temp_dir.h"
#include "tests/support/status_matchers.h"
#ifdef LOCUS_HAVE_POSTGRES
#include "tests/support/test_postgres.h"
#endif

namespace locus::storage {
namespace {

using ::locus::testing::IsOk;

core::CompensationState Advanced(int steps) {
  core::CompensationState state;
  state.closed_loop = true;
  state.gains = {0.2, 0.05};
  for (int i = 1; i <= steps; ++i) core::AdvanceCompensation(&state, 10 * i, {0.01 * i, 0.02});
  return state;
}

void ExpectSame(const core::CompensationState& a, const core::CompensationState& b) {
  EXPECT_EQ(a.closed_loop, b.closed_loop);
  EXPECT_EQ(a.gains.proportional, b.gains.proportional);
  EXPECT_EQ(a.gains.integral, b.gains.integral);
  EXPECT_EQ(a.integral_error_m, b.integral_error_m);
  EXPECT_EQ(a.delta_z_m, b.delta_z_m);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.last_step, b.last_step);
  ASSERT_EQ(a.history.size(), b.history.size());
  for (std::size_t i = 0; i < a.history.size(); ++i) {
    EXPECT_EQ(a.history[i].step, b.history[i].step);
    EXPECT_EQ(a.history[i].error_m, b.history[i].error_m);
    EXPECT_EQ(a.history[i].delta_z_m, b.history[i].delta_z_m);
    EXPECT_EQ(a.history[i].closed_loop, b.history[i].closed_loop);
    EXPECT_EQ(a.history[i].contacts, b.history[i].contacts);
  }
}

// Saves `steps` steps one by one as the server does.
void SaveSteps(SourceStateStore& store, const std::string& source, int steps) {
  for (int i = 1; i <= steps; ++i) ASSERT_THAT(store.SaveStep(source, Advanced(i)), IsOk());
}

class SourceStateStoreTest : public ::testing::TestWithParam<std::string> {
 protected:
  std::unique_ptr<SourceStateStore> Open() {
    if (GetParam() == "memory") {
      if (memory_ == nullptr) memory_ = NewMemorySourceStateStore();
      return std::move(memory_);
    }
    std::string spec = "rocksdb:" + dir_.path();
#ifdef LOCUS_HAVE_POSTGRES
    if (GetParam() == "postgres") {
      auto cluster = testing::TestPostgres::Shared();
      EXPECT_THAT(cluster, IsOk());
      if (!cluster.ok()) return nullptr;
      auto database = (*cluster)->NewDatabase();
      EXPECT_THAT(database, IsOk());
      if (!database.ok()) return nullptr;
      database_ = *std::move(database);
      spec = "postgres:" + database_->uri();
    }
#endif
    auto store = OpenSourceStateStore(spec);
    EXPECT_THAT(store, IsOk());
    return store.ok() ? *std::move(store) : nullptr;
  }
  testing::TempDir dir_;
#ifdef LOCUS_HAVE_POSTGRES
  std::unique_ptr<testing::TestPostgres::Database> database_;
#endif
  std::unique_ptr<SourceStateStore> memory_;
};

TEST_P(SourceStateStoreTest, KeepsEachSourcesStateAndHistory) {
  std::unique_ptr<SourceStateStore> store = Open();
  SaveSteps(*store, "robot-a", 7);
  SaveSteps(*store, "robot-b", 2);
  auto loaded = store->LoadCompensation();
  ASSERT_THAT(loaded, IsOk());
  ASSERT_EQ(loaded->size(), 2u);
  ExpectSame(loaded->at("robot-a"), Advanced(7));
  ExpectSame(loaded->at("robot-b"), Advanced(2));
}

TEST_P(SourceStateStoreTest, AResetConfigurationDropsTheHistory) {
  std::unique_ptr<SourceStateStore> store = Open();
  SaveSteps(*store, "robot-a", 4);
  SaveSteps(*store, "robot-b", 3);
  core::CompensationState reset = Advanced(4);
  core::ConfigureCompensationState(&reset, false, std::nullopt, /*reset=*/true);
  ASSERT_THAT(store->SaveConfiguration("robot-a", reset, /*history_cleared=*/true), IsOk());
  auto loaded = store->LoadCompensation();
  ASSERT_THAT(loaded, IsOk());
  ExpectSame(loaded->at("robot-a"), reset);
  ExpectSame(loaded->at("robot-b"), Advanced(3));
}

TEST_P(SourceStateStoreTest, KeepsEachSourcesCalibrationBesideItsController) {
  std::unique_ptr<SourceStateStore> store = Open();
  SaveSteps(*store, "robot-a", 2);
  core::SensorCalibration calibration;
  calibration.sensor_in_body = core::PoseFromTranslationRpy({0.5, 0.01, 1.5}, 0.01, 0.96, -0.02);
  calibration.accuracy_m = 0.021;
  calibration.fitted_ns = 1'700'000'000'000'000'000;
  ASSERT_THAT(store->SaveCalibration("robot-a", calibration), IsOk());
  auto calibrations = store->LoadCalibrations();
  ASSERT_THAT(calibrations, IsOk());
  ASSERT_EQ(calibrations->size(), 1u);
  const core::SensorCalibration& kept = calibrations->at("robot-a");
  EXPECT_TRUE(kept.sensor_in_body.isApprox(calibration.sensor_in_body, 1e-12));
  EXPECT_EQ(kept.accuracy_m, 0.021);
  EXPECT_EQ(kept.fitted_ns, calibration.fitted_ns);
  // The controller is untouched by it.
  auto loaded = store->LoadCompensation();
  ASSERT_THAT(loaded, IsOk());
  ExpectSame(loaded->at("robot-a"), Advanced(2));
}

INSTANTIATE_TEST_SUITE_P(Backends, SourceStateStoreTest,
                         ::testing::Values("memory", "rocksdb"
#ifdef LOCUS_HAVE_POSTGRES
                                           ,
                                           "postgres"
#endif
                                           ),
                         [](const auto& info) { return info.param; });

TEST(RocksDbSourceStateStore, WhatWasSavedIsThereAfterAReopen) {
  testing::TempDir dir;
  {
    auto store = OpenSourceStateStore("rocksdb:" + dir.path());
    ASSERT_THAT(store, IsOk());
    SaveSteps(**store, "robot-a", 5);
  }
  auto reopened = OpenSourceStateStore("rocksdb:" + dir.path());
  ASSERT_THAT(reopened, IsOk());
  auto loaded = (*reopened)->LoadCompensation();
  ASSERT_THAT(loaded, IsOk());
  ExpectSame(loaded->at("robot-a"), Advanced(5));
}

#ifdef LOCUS_HAVE_POSTGRES
TEST(PostgresSourceStateStore, WhatWasSavedIsThereForAnotherReplica) {
  auto database = testing::TestPostgres::NewSharedDatabase();
  ASSERT_THAT(database, IsOk());
  const std::string spec = "postgres:" + (*database)->uri();
  auto first = OpenSourceStateStore(spec);
  ASSERT_THAT(first, IsOk());
  SaveSteps(**first, "robot-a", 5);
  auto second = OpenSourceStateStore(spec);
  ASSERT_THAT(second, IsOk());
  auto loaded = (*second)->LoadCompensation();
  ASSERT_THAT(loaded, IsOk());
  ExpectSame(loaded->at("robot-a"), Advanced(5));
}
#endif

TEST(SourceStateStore, AnUnknownSpecIsRefusedNamingTheFlag) {
  EXPECT_THAT(
      OpenSourceStateStore("tape:/dev/st0"),
      testing::StatusIs(absl::StatusCode::kInvalidArgument, ::testing::HasSubstr("--store")));
}

// One --store value opens both stores: a value one of them refuses, the
// other refuses with the same words.
TEST(SourceStateStore, RefusesEveryStoreValueTheFrameStoreRefusesWithTheSameMessage) {
  for (const char* spec : {"", "redis:foo", "rocksdb:", "Memory", "rocksdb", "postgres:"}) {
    const absl::StatusOr<std::unique_ptr<FrameStore>> frames = OpenFrameStore(spec);
    const absl::StatusOr<std::unique_ptr<SourceStateStore>> state = OpenSourceStateStore(spec);
    ASSERT_FALSE(frames.ok()) << spec;
    EXPECT_THAT(state, testing::StatusIs(frames.status().code(),
                                         ::testing::Eq(std::string(frames.status().message()))))
        << spec;
  }
}

}  // namespace
}  // namespace locus::storage
