// The frame log (--record, --source log): records read back bit for bit, a
// damaged log is refused naming the file and the record, and a replay at
// recorded speed keeps the frames' acquisition spacing.

#include "sensor_bridge/bridge/frame_log.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "absl/time/clock.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "proto/conversions.h"
#include "sensor_bridge/bridge/log_frame_source.h"
#include "sensor_bridge/bridge/recording_frame_source.h"
#include "sensor_bridge/bridge/sim_frame_source.h"
#include "tests/proto/test_frames.h"
#include "tests/support/status_matchers.h"
#include "tests/support/temp_path.h"

namespace locus::bridge {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;
using ::locus::testing::TempPath;
using ::testing::HasSubstr;

v1::Frame SmallFrame(uint64_t id, int64_t acquired_ns) {
  v1::Frame frame;
  frame.set_source_id("log-test");
  frame.set_frame_id(id);
  frame.set_acquired_ns(acquired_ns);
  frame.set_range_counts(std::string(100 + id, static_cast<char>(id)));
  return frame;
}

std::string WriteLog(const std::string& name, int frames, int64_t spacing_ns = 1) {
  const std::string path = TempPath(name);
  auto writer = FrameLogWriter::Create(path);
  EXPECT_THAT(writer, IsOk());
  for (int i = 1; i <= frames; ++i) {
    EXPECT_THAT((*writer)->Append(SmallFrame(i, 1'000'000'000 + i * spacing_ns)), IsOk());
  }
  return path;
}

TEST(FrameLog, RecordsReadBackBitForBitThenTheLogEnds) {
  const std::string path = WriteLog("two.lclg", 2);
  auto reader = FrameLogReader::Open(path);
  ASSERT_THAT(reader, IsOk());
  for (uint64_t id = 1; id <= 2; ++id) {
    auto frame = (*reader)->Next();
    ASSERT_THAT(frame, IsOk());
    ASSERT_TRUE(frame->has_value());
    EXPECT_EQ((*frame)->SerializeAsString(),
              SmallFrame(id, 1'000'000'000 + static_cast<int64_t>(id)).SerializeAsString());
  }
  auto end = (*reader)->Next();
  ASSERT_THAT(end, IsOk());
  EXPECT_FALSE(end->has_value());
  std::filesystem::remove(path);
}

TEST(FrameLog, ARecordCutShortIsDataLossNamingTheRecordAndItsOffset) {
  const std::string path = WriteLog("cut.lclg", 2);
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 5);
  auto reader = FrameLogReader::Open(path);
  ASSERT_THAT(reader, IsOk());
  ASSERT_THAT((*reader)->Next(), IsOk());
  // Record 1: 8-byte header, a 1-byte length, its bytes.
  const std::string offset = std::to_string(8 + 1 + SmallFrame(1, 1'000'000'001).ByteSizeLong());
  EXPECT_THAT((*reader)->Next(),
              StatusIs(absl::StatusCode::kDataLoss,
                       HasSubstr(path + ": record 2 at offset " + offset + ": cut short")));
  std::filesystem::remove(path);
}

TEST(FrameLog, AnAbsurdRecordLengthIsDataLossWithoutReadingIt) {
  const std::string path = WriteLog("huge.lclg", 0);
  {
    std::ofstream out(path, std::ios::binary | std::ios::app);
    out.write("\xff\xff\xff\xff\x0f", 5);  // 2^32 - 1 bytes
  }
  auto reader = FrameLogReader::Open(path);
  ASSERT_THAT(reader, IsOk());
  EXPECT_THAT((*reader)->Next(),
              StatusIs(absl::StatusCode::kDataLoss, HasSubstr("length 4294967295 bytes exceeds")));
  std::filesystem::remove(path);
}

TEST(FrameLog, AFileThatIsNoLogOrOfAnotherVersionIsRefusedNamingIt) {
  const std::string path = TempPath("other.lclg");
  {
    std::ofstream out(path, std::ios::binary);
    out << "PNG and more";
  }
  EXPECT_THAT(FrameLogReader::Open(path),
              StatusIs(absl::StatusCode::kDataLoss, HasSubstr(path + ": not a frame log")));
  {
    std::ofstream out(path, std::ios::binary);
    out.write("LCLG\x02\x00\x00\x00", 8);
  }
  EXPECT_THAT(FrameLogReader::Open(path),
              StatusIs(absl::StatusCode::kFailedPrecondition, HasSubstr("version 2")));
  std::filesystem::remove(path);
  EXPECT_THAT(FrameLogReader::Open(path), StatusIs(absl::StatusCode::kNotFound, HasSubstr(path)));
}

TEST(FrameLog, ARecordingOfTheSimulatorReplaysTheVeryFramesSent) {
  const std::string path = TempPath("sim.lclg");
  SimSourceOptions options;
  options.scenario = sim::Scenario::kField;
  options.steps = 2;
  auto sim = SimFrameSource::Create(options);
  ASSERT_THAT(sim, IsOk());
  auto writer = FrameLogWriter::Create(path);
  ASSERT_THAT(writer, IsOk());
  RecordingFrameSource recording(*std::move(sim), *std::move(writer));
  auto sent_1 = recording.NextToSend();
  auto sent_2 = recording.NextToSend();
  ASSERT_THAT(sent_1, IsOk());
  ASSERT_THAT(sent_2, IsOk());
  auto replay = LogFrameSource::Open(path, ReplayRate::kMax);
  ASSERT_THAT(replay, IsOk());
  for (const auto* sent : {&sent_1, &sent_2}) {
    auto again = (*replay)->NextToSend();
    ASSERT_THAT(again, IsOk());
    ASSERT_TRUE(again->has_value());
    EXPECT_EQ((*again)->SerializeAsString(), (**sent)->SerializeAsString());
  }
  std::filesystem::remove(path);
}

TEST(LogFrameSource, ReplaysTheRecordedBytesWhereAConversionRoundTripWouldNot) {
  // A frame whose poses do not survive wire -> core -> wire bit for bit
  // (the rotation goes through a matrix): most general rotations.
  v1::Frame recorded;
  bool drifts = false;
  for (uint32_t seed = 1; seed <= 20 && !drifts; ++seed) {
    recorded.Clear();
    proto::FrameToProto(locus::testing::MakeTestFrame("drift", seed, 1'000'000'000, 4, 4, seed),
                        &recorded);
    absl::StatusOr<core::RangeFrame> core_frame = proto::FrameFromProto(recorded);
    ASSERT_THAT(core_frame, IsOk());
    v1::Frame again;
    proto::FrameToProto(*core_frame, &again);
    drifts = again.SerializeAsString() != recorded.SerializeAsString();
  }
  ASSERT_TRUE(drifts) << "no test frame whose conversion drifts: this test shows nothing";
  const std::string path = TempPath("drift.lclg");
  auto writer = FrameLogWriter::Create(path);
  ASSERT_THAT(writer, IsOk());
  ASSERT_THAT((*writer)->Append(recorded), IsOk());
  auto source = LogFrameSource::Open(path, ReplayRate::kMax);
  ASSERT_THAT(source, IsOk());
  auto sent = (*source)->NextToSend();
  ASSERT_THAT(sent, IsOk());
  ASSERT_TRUE(sent->has_value());
  EXPECT_EQ((*sent)->SerializeAsString(), recorded.SerializeAsString());
  std::filesystem::remove(path);
}

TEST(LogFrameSource, AtRecordedSpeedFramesAreAsFarApartAsTheirAcquisitions) {
  const std::string path = WriteLog("paced.lclg", 3, 150'000'000);
  auto source = LogFrameSource::Open(path, ReplayRate::kRecorded);
  ASSERT_THAT(source, IsOk());
  const absl::Time start = absl::Now();
  for (int i = 0; i < 3; ++i) ASSERT_THAT((*source)->NextToSend(), IsOk());
  EXPECT_GE(absl::Now() - start, absl::Milliseconds(300));
  std::filesystem::remove(path);
}

TEST(LogFrameSource, RateNamesAreRecordedAndMax) {
  EXPECT_THAT(ParseReplayRate("recorded"), IsOk());
  EXPECT_THAT(ParseReplayRate("max"), IsOk());
  EXPECT_THAT(ParseReplayRate("fast"),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--rate")));
}

}  // namespace
}  // namespace locus::bridge
