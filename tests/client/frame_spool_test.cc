// The bridge's spool (sensor_bridge/bridge/frame_spool.h): order, bounds,
// and what survives a reopen, a torn write and a damaged file.

#include "sensor_bridge/bridge/frame_spool.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "proto/conversions.h"
#include "tests/client/fake_terrain_map_service.h"
#include "tests/client/spool_frames.h"
#include "tests/storage/temp_dir.h"
#include "tests/support/status_matchers.h"

namespace locus::bridge {
namespace {

namespace fs = std::filesystem;
using ::locus::testing::FrameBytes;
using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;
using ::locus::testing::Wire;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::IsEmpty;

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::unique_ptr<FrameSpool> OpenOrDie(const SpoolOptions& options) {
  absl::StatusOr<std::unique_ptr<FrameSpool>> spool = FrameSpool::Open(options);
  EXPECT_THAT(spool, IsOk());
  return spool.ok() ? *std::move(spool) : nullptr;
}

std::vector<std::string> FrameFiles(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(fs::path(dir) / "frames")) {
    names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

class FrameSpoolTest : public ::testing::TestWithParam<bool> {
 protected:
  SpoolOptions Options() const {
    return {.dir = GetParam() ? dir_.path() : "", .max_bytes = 1 << 20, .source_key = "sim a"};
  }
  testing::TempDir dir_;
};

TEST_P(FrameSpoolTest, FramesLeaveInOrderOnceAcked) {
  std::unique_ptr<FrameSpool> spool = OpenOrDie(Options());
  for (uint64_t id = 1; id <= 3; ++id) ASSERT_THAT(spool->Append(Wire(id), id - 1), IsOk());
  spool->CloseInput();
  std::vector<uint64_t> sent;
  while (std::optional<SpoolEntry> entry = spool->TakeNext()) {
    sent.push_back(entry->frame.frame_id());
    EXPECT_EQ(entry->frame.SerializeAsString(), Wire(entry->frame.frame_id()).SerializeAsString());
    ASSERT_THAT(spool->Ack(entry->seq, entry->frame.frame_id() == 2), IsOk());
  }
  EXPECT_THAT(sent, ElementsAre(1, 2, 3));
  const SpoolCounters counters = spool->counters();
  EXPECT_EQ(counters.appended, 3);
  EXPECT_EQ(counters.acked, 3);
  EXPECT_EQ(counters.duplicates, 1);
  EXPECT_EQ(counters.waiting, 0);
  EXPECT_EQ(counters.bytes, 0);
  if (GetParam()) {
    EXPECT_THAT(FrameFiles(dir_.path()), IsEmpty());
  }
}

TEST_P(FrameSpoolTest, AReleasedFrameIsSentAgainFirst) {
  std::unique_ptr<FrameSpool> spool = OpenOrDie(Options());
  ASSERT_THAT(spool->Append(Wire(1), 0), IsOk());
  ASSERT_THAT(spool->Append(Wire(2), 1), IsOk());
  std::optional<SpoolEntry> first = spool->TakeNext();
  ASSERT_TRUE(first.has_value());
  spool->Release(first->seq);
  std::optional<SpoolEntry> again = spool->TakeNext();
  ASSERT_TRUE(again.has_value());
  EXPECT_EQ(again->frame.frame_id(), 1u);
}

TEST_P(FrameSpoolTest, AFullSpoolDropsTheOldestFramesNotBeingSentAndCountsThem) {
  SpoolOptions options = Options();
  options.max_bytes = 3 * FrameBytes();
  std::unique_ptr<FrameSpool> spool = OpenOrDie(options);
  for (uint64_t id = 1; id <= 3; ++id) ASSERT_THAT(spool->Append(Wire(id), id - 1), IsOk());
  std::optional<SpoolEntry> sending = spool->TakeNext();  // frame 1, in flight
  ASSERT_TRUE(sending.has_value());
  absl::StatusOr<std::vector<std::string>> dropped = spool->Append(Wire(4), 3);
  ASSERT_THAT(dropped, IsOk());
  EXPECT_THAT(*dropped, ElementsAre("test/2"));
  dropped = spool->Append(Wire(5), 4);
  ASSERT_THAT(dropped, IsOk());
  EXPECT_THAT(*dropped, ElementsAre("test/3"));
  EXPECT_EQ(spool->counters().dropped, 2);
  EXPECT_EQ(spool->counters().waiting, 3);
  ASSERT_THAT(spool->Ack(sending->seq, false), IsOk());
  spool->CloseInput();
  std::vector<uint64_t> rest;
  while (std::optional<SpoolEntry> entry = spool->TakeNext()) {
    rest.push_back(entry->frame.frame_id());
    ASSERT_THAT(spool->Ack(entry->seq, false), IsOk());
  }
  EXPECT_THAT(rest, ElementsAre(4, 5));
}

TEST_P(FrameSpoolTest, AFrameLargerThanTheSpoolIsRefusedNamingTheFlag) {
  SpoolOptions options = Options();
  options.max_bytes = 10;
  std::unique_ptr<FrameSpool> spool = OpenOrDie(options);
  EXPECT_THAT(spool->Append(Wire(1), 0),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--spool-mb")));
}

TEST_P(FrameSpoolTest, RefusedFramesLeaveAndAreCounted) {
  std::unique_ptr<FrameSpool> spool = OpenOrDie(Options());
  ASSERT_THAT(spool->Append(Wire(1), 0), IsOk());
  std::optional<SpoolEntry> entry = spool->TakeNext();
  ASSERT_TRUE(entry.has_value());
  ASSERT_THAT(spool->Refuse(entry->seq), IsOk());
  EXPECT_EQ(spool->counters().refused, 1);
  EXPECT_EQ(spool->counters().totals.refused, 1);
  EXPECT_EQ(spool->counters().waiting, 0);
}

TEST_P(FrameSpoolTest, InterruptEndsAWaitingTake) {
  std::unique_ptr<FrameSpool> spool = OpenOrDie(Options());
  std::thread interrupter([&] {
    absl::SleepFor(absl::Milliseconds(50));
    spool->Interrupt();
  });
  EXPECT_FALSE(spool->TakeNext().has_value());
  interrupter.join();
}

INSTANTIATE_TEST_SUITE_P(MemoryAndDisk, FrameSpoolTest, ::testing::Bool(),
                         [](const auto& info) { return info.param ? "Disk" : "Memory"; });

class DiskSpoolTest : public ::testing::Test {
 protected:
  SpoolOptions Options(std::string key = "sim a") const {
    return {.dir = dir_.path(), .max_bytes = 1 << 20, .source_key = std::move(key)};
  }
  testing::TempDir dir_;
};

TEST_F(DiskSpoolTest, AReopenedSpoolResumesItsFramesAndItsSourcePosition) {
  {
    std::unique_ptr<FrameSpool> spool = OpenOrDie(Options());
    for (uint64_t id = 1; id <= 4; ++id) ASSERT_THAT(spool->Append(Wire(id), id - 1), IsOk());
    std::optional<SpoolEntry> entry = spool->TakeNext();
    ASSERT_THAT(spool->Ack(entry->seq, false), IsOk());
    entry = spool->TakeNext();  // frame 2 in flight when the bridge dies
  }
  std::unique_ptr<FrameSpool> spool = OpenOrDie(Options());
  EXPECT_EQ(spool->resume_position(), 4);
  EXPECT_EQ(spool->counters().resumed, 3);
  spool->CloseInput();
  std::vector<uint64_t> sent;
  while (std::optional<SpoolEntry> entry = spool->TakeNext()) {
    sent.push_back(entry->frame.frame_id());
    EXPECT_EQ(entry->position, static_cast<int64_t>(entry->frame.frame_id()) - 1);
    ASSERT_THAT(spool->Ack(entry->seq, false), IsOk());
  }
  EXPECT_THAT(sent, ElementsAre(2, 3, 4));
}

TEST_F(DiskSpoolTest, APositionLostWithTheStateFileIsRecoveredFromTheFrames) {
  {
    std::unique_ptr<FrameSpool> spool = OpenOrDie(Options());
    for (uint64_t id = 1; id <= 3; ++id) ASSERT_THAT(spool->Append(Wire(id), id - 1), IsOk());
  }
  // A crash after frame 3's file was in place, before the state said so.
  const std::string state = dir_.path() + "/LOCUS-SPOOL";
  std::string text = ReadAll(state);
  text.replace(text.find("next_position 3"), 15, "next_position 1");
  std::ofstream(state) << text;
  std::unique_ptr<FrameSpool> spool = OpenOrDie(Options());
  EXPECT_EQ(spool->resume_position(), 3);
}

TEST_F(DiskSpoolTest, AnotherSourceStartsOverButItsFramesAreStillSent) {
  {
    std::unique_ptr<FrameSpool> spool = OpenOrDie(Options("sim a"));
    ASSERT_THAT(spool->Append(Wire(1), 0), IsOk());
  }
  {
    std::unique_ptr<FrameSpool> spool = OpenOrDie(Options("sim b"));
    EXPECT_EQ(spool->resume_position(), 0);
    EXPECT_EQ(spool->counters().resumed, 1);
    ASSERT_THAT(spool->Append(Wire(7), 0), IsOk());
  }
  // Reopened for b: frame 1 of a (position 0) does not count for b.
  std::unique_ptr<FrameSpool> spool = OpenOrDie(Options("sim b"));
  EXPECT_EQ(spool->resume_position(), 1);
  EXPECT_EQ(spool->counters().resumed, 2);
}

TEST_F(DiskSpoolTest, TornWritesAreRemovedAndDamagedFilesSetAsideNeverSent) {
  {
    std::unique_ptr<FrameSpool> spool = OpenOrDie(Options());
    for (uint64_t id = 1; id <= 3; ++id) ASSERT_THAT(spool->Append(Wire(id), id - 1), IsOk());
  }
  const fs::path frames = fs::path(dir_.path()) / "frames";
  const std::vector<std::string> files = FrameFiles(dir_.path());
  ASSERT_EQ(files.size(), 3u);
  // A write cut short by a crash, and a file whose bytes went bad.
  std::ofstream(frames / "0000000000000009.tmp") << "half a fra";
  std::string bytes = ReadAll((frames / files[1]).string());
  bytes[bytes.size() - 3] ^= 0x40;
  std::ofstream(frames / files[1], std::ios::binary) << bytes;
  std::unique_ptr<FrameSpool> spool = OpenOrDie(Options());
  EXPECT_EQ(spool->counters().damaged, 1);
  EXPECT_EQ(spool->counters().resumed, 2);
  EXPECT_FALSE(fs::exists(frames / "0000000000000009.tmp"));
  EXPECT_TRUE(fs::exists(frames / "0000000000000002.damaged"));
  spool->CloseInput();
  std::vector<uint64_t> sent;
  while (std::optional<SpoolEntry> entry = spool->TakeNext()) {
    sent.push_back(entry->frame.frame_id());
    ASSERT_THAT(spool->Ack(entry->seq, false), IsOk());
  }
  EXPECT_THAT(sent, ElementsAre(1, 3));
  // A new frame takes the next number, not the damaged one's.
  ASSERT_THAT(spool->Append(Wire(4), 3), IsOk());
  EXPECT_TRUE(fs::exists(frames / "0000000000000004.frame"));
}

TEST_F(DiskSpoolTest, AFileTheStateCountsGoneIsRemovedOnOpenNotSentAgainOrCountedTwice) {
  const fs::path frames = fs::path(dir_.path()) / "frames";
  const std::string state = dir_.path() + "/LOCUS-SPOOL";
  std::string acked_file, state_after_ack;
  {
    std::unique_ptr<FrameSpool> spool = OpenOrDie(Options());
    for (uint64_t id = 1; id <= 2; ++id) ASSERT_THAT(spool->Append(Wire(id), id - 1), IsOk());
    std::optional<SpoolEntry> entry = spool->TakeNext();
    acked_file = ReadAll((frames / "0000000000000001.frame").string());
    ASSERT_THAT(spool->Ack(entry->seq, false), IsOk());
    state_after_ack = ReadAll(state);
  }
  // A kill -9 after the state counted frame 1 acked, before its unlink: that
  // state, and the file still there.
  EXPECT_THAT(state_after_ack, HasSubstr("\nacked 1\n"));
  EXPECT_THAT(state_after_ack, HasSubstr("\nremoved 1\n"));
  std::ofstream(state) << state_after_ack;
  std::ofstream(frames / "0000000000000001.frame", std::ios::binary) << acked_file;
  std::unique_ptr<FrameSpool> spool = OpenOrDie(Options());
  EXPECT_FALSE(fs::exists(frames / "0000000000000001.frame"));
  EXPECT_EQ(spool->counters().resumed, 1);
  const SpoolTotals totals = spool->counters().totals;
  EXPECT_EQ(totals.taken, 2);
  EXPECT_EQ(totals.acked, 1);
  EXPECT_EQ(spool->resume_position(), 2);
}

TEST_F(DiskSpoolTest, AFrameFileTheStateDoesNotCountYetIsCountedTakenOnOpen) {
  {
    std::unique_ptr<FrameSpool> spool = OpenOrDie(Options());
    for (uint64_t id = 1; id <= 3; ++id) ASSERT_THAT(spool->Append(Wire(id), id - 1), IsOk());
  }
  // A kill -9 after frame 3's file was in place, before the state said so.
  const std::string state = dir_.path() + "/LOCUS-SPOOL";
  std::string text = ReadAll(state);
  text.replace(text.find("taken 3\ntaken_through 3"), 23, "taken 2\ntaken_through 2");
  std::ofstream(state) << text;
  std::unique_ptr<FrameSpool> spool = OpenOrDie(Options());
  EXPECT_EQ(spool->counters().totals.taken, 3);
  EXPECT_EQ(spool->counters().waiting, 3);
}

TEST_F(DiskSpoolTest, AMalformedStateFileIsRefusedNamingIt) {
  std::ofstream(dir_.path() + "/LOCUS-SPOOL") << "something else\n";
  EXPECT_THAT(FrameSpool::Open(Options()),
              StatusIs(absl::StatusCode::kFailedPrecondition, HasSubstr("LOCUS-SPOOL")));
}

}  // namespace
}  // namespace locus::bridge
