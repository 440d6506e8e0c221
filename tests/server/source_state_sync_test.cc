// Two replicas' registries over one SourceStateStore (a database shared by
// replicas, here the memory store standing in for it): what one changes is
// the other's only once the change reaches it (ApplySourceStateChanges, as
// the store's change feed delivers it), for the source named, and for every
// source at a resync.

#include "server/source_state_sync.h"

#include <memory>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/calibration_service.h"
#include "server/compensation_service.h"
#include "storage/source_state_store.h"
#include "tests/server/mount_calibration.h"
#include "tests/support/status_matchers.h"

namespace locus::server {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::MountUp;
using ::testing::ElementsAre;
using ::testing::IsEmpty;
using ::testing::Pair;

// A registry pair of one replica.
struct Replica {
  std::unique_ptr<CompensationRegistry> compensation;
  std::unique_ptr<CalibrationRegistry> calibration;
};

Replica Open(storage::SourceStateStore& store) {
  auto compensation = CompensationRegistry::Open(&store);
  auto calibration = CalibrationRegistry::Open(&store);
  EXPECT_THAT(compensation, IsOk());
  EXPECT_THAT(calibration, IsOk());
  return {*std::move(compensation), *std::move(calibration)};
}

// Closed loop, then one step whose feet stand 5 cm above the map.
void Correct(CompensationRegistry& registry, const std::string& source_id) {
  proto::ParsedCompensationConfig config;
  config.source_id = source_id;
  config.closed_loop = true;
  ASSERT_THAT(registry.Configure(config), IsOk());
  ASSERT_THAT(registry.RecordStep(source_id, 1, {0.05, 0.05}), IsOk());
}

TEST(SourceStateSync, AChangeIsTheOtherReplicasOnceItsNotificationArrives) {
  std::unique_ptr<storage::SourceStateStore> store = storage::NewMemorySourceStateStore();
  Replica a = Open(*store);
  Replica b = Open(*store);
  Correct(*a.compensation, "left");
  ASSERT_THAT(a.calibration->Set("left", MountUp(1.5)), IsOk());
  ASSERT_GT(a.compensation->CorrectionsInForce().at("left"), 0.0);
  // Loaded at its start, B knows nothing of it yet.
  EXPECT_THAT(b.compensation->CorrectionsInForce(), IsEmpty());
  EXPECT_EQ(b.calibration->Get("left"), std::nullopt);

  ApplySourceStateChanges({.source_states = {"left", "left"}}, *b.compensation, *b.calibration);
  EXPECT_EQ(b.compensation->CorrectionsInForce(), a.compensation->CorrectionsInForce());
  EXPECT_EQ(b.compensation->State("left").steps, 1u);
  EXPECT_EQ(b.compensation->State("left").history.size(), 1u);
  ASSERT_NE(b.calibration->Get("left"), std::nullopt);
  EXPECT_EQ(b.calibration->Get("left")->sensor_in_body.translation().z(), 1.5);
  // B goes on from A's step: the step A recorded is not new to it.
  EXPECT_FALSE(b.compensation->CheckStepIsNew("left", 1).ok());
}

TEST(SourceStateSync, OnlyTheNamedSourceIsReadUnlessAResyncRereadsThemAll) {
  std::unique_ptr<storage::SourceStateStore> store = storage::NewMemorySourceStateStore();
  Replica a = Open(*store);
  Replica b = Open(*store);
  Correct(*a.compensation, "left");
  Correct(*a.compensation, "right");
  ASSERT_THAT(a.calibration->Set("right", MountUp(1.2)), IsOk());

  ApplySourceStateChanges({.source_states = {"left"}}, *b.compensation, *b.calibration);
  EXPECT_THAT(b.compensation->CorrectionsInForce(), ElementsAre(Pair("left", ::testing::Gt(0.0))));
  EXPECT_EQ(b.calibration->Get("right"), std::nullopt);

  // Notifications lost while the feed was down: a resync reads every source.
  ApplySourceStateChanges({.resync = true}, *b.compensation, *b.calibration);
  EXPECT_EQ(b.compensation->CorrectionsInForce(), a.compensation->CorrectionsInForce());
  EXPECT_NE(b.calibration->Get("right"), std::nullopt);
}

TEST(SourceStateSync, AResetElsewhereTakesTheCorrectionOutOfForce) {
  std::unique_ptr<storage::SourceStateStore> store = storage::NewMemorySourceStateStore();
  Replica a = Open(*store);
  Correct(*a.compensation, "left");
  Replica b = Open(*store);  // started after: it loaded the correction
  ASSERT_THAT(b.compensation->CorrectionsInForce(), ElementsAre(Pair("left", ::testing::Gt(0.0))));
  proto::ParsedCompensationConfig open_loop;
  open_loop.source_id = "left";
  open_loop.closed_loop = false;
  ASSERT_THAT(a.compensation->Configure(open_loop), IsOk());

  ApplySourceStateChanges({.source_states = {"left"}}, *b.compensation, *b.calibration);
  EXPECT_THAT(b.compensation->CorrectionsInForce(), IsEmpty());
  EXPECT_FALSE(b.compensation->State("left").closed_loop);
}

}  // namespace
}  // namespace locus::server
