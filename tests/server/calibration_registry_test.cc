// CalibrationRegistry's locking: a re-read of the store (another replica
// changed a calibration) may take the store's whole timeout when the
// database is cut off (15 s, storage/internal/pg_connection.h), and the
// GetCalibration RPC must not wait for it; a re-read that started before a
// Set must not undo it.

#include <memory>
#include <string>
#include <thread>

#include "absl/synchronization/notification.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/calibration_service.h"
#include "storage/source_state_store.h"
#include "tests/server/mount_calibration.h"
#include "tests/support/status_matchers.h"

namespace locus::server {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::MountUp;

constexpr absl::Duration kStall = absl::Seconds(5);

// The memory store, whose one-source calibration read waits for `release`
// (kStall at most) once `block` is set (a database that stopped answering).
class StallingStore : public storage::SourceStateStore {
 public:
  absl::StatusOr<std::map<std::string, core::CompensationState>> LoadCompensation() const override {
    return inner_->LoadCompensation();
  }
  absl::Status SaveStep(const std::string& source_id,
                        const core::CompensationState& state) override {
    return inner_->SaveStep(source_id, state);
  }
  absl::Status SaveConfiguration(const std::string& source_id, const core::CompensationState& state,
                                 bool history_cleared) override {
    return inner_->SaveConfiguration(source_id, state, history_cleared);
  }
  absl::StatusOr<std::map<std::string, core::SensorCalibration>> LoadCalibrations() const override {
    return inner_->LoadCalibrations();
  }
  absl::StatusOr<std::optional<core::SensorCalibration>> LoadSourceCalibration(
      const std::string& source_id) const override {
    absl::StatusOr<std::optional<core::SensorCalibration>> read =
        inner_->LoadSourceCalibration(source_id);
    if (block) {
      reading.Notify();
      // Bounded, so that a registry whose Get waits for the read fails the
      // test rather than hangs it.
      release.WaitForNotificationWithTimeout(kStall);
    }
    return read;
  }
  absl::Status SaveCalibration(const std::string& source_id,
                               const core::SensorCalibration& calibration) override {
    return inner_->SaveCalibration(source_id, calibration);
  }

  bool block = false;
  mutable absl::Notification reading;
  absl::Notification release;

 private:
  std::unique_ptr<storage::SourceStateStore> inner_ = storage::NewMemorySourceStateStore();
};

// A registry over the stalling store holding 1.5 m for "rover", and a
// re-read of it under way, stalled in the store.
class CalibrationRegistryTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto opened = CalibrationRegistry::Open(&store_);
    ASSERT_THAT(opened, IsOk());
    registry_ = *std::move(opened);
    ASSERT_THAT(registry_->Set("rover", MountUp(1.5)), IsOk());
    store_.block = true;
    reload_ = std::thread([this] { EXPECT_THAT(registry_->Reload("rover"), IsOk()); });
    store_.reading.WaitForNotification();
  }
  void TearDown() override {
    if (!store_.release.HasBeenNotified()) store_.release.Notify();
    if (reload_.joinable()) reload_.join();
  }

  StallingStore store_;
  std::unique_ptr<CalibrationRegistry> registry_;
  std::thread reload_;
};

TEST_F(CalibrationRegistryTest, GetDoesNotWaitForAReReadOfAStoreThatStoppedAnswering) {
  const absl::Time start = absl::Now();
  const std::optional<core::SensorCalibration> got = registry_->Get("rover");
  const absl::Duration waited = absl::Now() - start;
  store_.release.Notify();
  reload_.join();
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->sensor_in_body.translation().z(), 1.5);
  // The re-read is held until released, after this Get: a Get that waited
  // for it waited the whole stall.
  EXPECT_LT(waited, kStall / 2);
}

TEST_F(CalibrationRegistryTest, ASetWhileAReReadIsUnderWayIsNotUndoneByIt) {
  // The re-read read 1.5 and is stalled; this Set waits for it, then wins.
  std::thread set([&] { EXPECT_THAT(registry_->Set("rover", MountUp(2.0)), IsOk()); });
  absl::SleepFor(absl::Milliseconds(50));
  store_.release.Notify();
  reload_.join();
  set.join();
  ASSERT_TRUE(registry_->Get("rover").has_value());
  EXPECT_EQ(registry_->Get("rover")->sensor_in_body.translation().z(), 2.0);
}

}  // namespace
}  // namespace locus::server
