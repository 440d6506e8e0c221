#include "storage/internal/record_format.h"

#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/proto/test_frames.h"
#include "tests/storage/stored_frames.h"
#include "tests/support/status_matchers.h"

namespace locus::storage::internal {
namespace {

using ::locus::testing::ExpectSameFrame;
using ::locus::testing::IsOk;
using ::locus::testing::MakeStoredFrame;
using ::locus::testing::StatusIs;
using ::testing::HasSubstr;
using namespace std::string_literals;

TEST(RecordFormatTest, Crc32cMatchesTheStandardCheckValue) {
  EXPECT_EQ(Crc32c("123456789"), 0xE3069283u);
  EXPECT_EQ(Crc32c(""), 0u);
}

TEST(RecordFormatTest, HeaderIsMagicVersionChecksum) {
  const std::string record = EncodeFrameRecord(MakeStoredFrame("s", 1, 2));
  ASSERT_GT(record.size(), kRecordHeaderBytes);
  EXPECT_EQ(record.substr(0, 4), "LCF1");
  EXPECT_EQ(record.substr(4, 4), std::string("\x05\x00\x00\x00", 4));
  const uint32_t crc = Crc32c(std::string_view(record).substr(kRecordHeaderBytes));
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(static_cast<uint8_t>(record[8 + i]), (crc >> (8 * i)) & 0xFF);
  }
}

TEST(RecordFormatTest, RecordRoundTrips) {
  const core::PreprocessedFrame frame = MakeStoredFrame("s", 1, 2);
  const absl::StatusOr<core::PreprocessedFrame> decoded =
      DecodeFrameRecord(EncodeFrameRecord(frame), {"s", 1});
  ASSERT_THAT(decoded, IsOk());
  ExpectSameFrame(*decoded, frame);
}

TEST(RecordFormatTest, AnyNumberOfLegsRoundTripsWithTheirGeometry) {
  for (const int legs : {0, 1, 4, core::kMaxLegCount}) {
    core::RangeFrame tags = ::locus::testing::MakeTestFrame("s", 1, 2, 6, 5);
    tags.robot.legs.resize(static_cast<std::size_t>(legs));
    for (int i = 0; i < legs; ++i) {
      core::LegState& leg = tags.robot.legs[static_cast<std::size_t>(i)];
      leg.foot_in_body_m = {0.4 * i, -0.2, -1.0};
      leg.in_contact = i % 3 == 0;
      leg.hip_in_body_m = {0.4 * i, -0.1, 0.0};
      leg.radius_m = 0.01 * (i + 1);
    }
    absl::StatusOr<core::PreprocessedFrame> frame = core::PreprocessFrame(tags);
    ASSERT_THAT(frame, IsOk());
    const absl::StatusOr<core::PreprocessedFrame> decoded =
        DecodeFrameRecord(EncodeFrameRecord(*frame), {"s", 1});
    ASSERT_THAT(decoded, IsOk()) << legs;
    ExpectSameFrame(*decoded, *frame);
    const absl::StatusOr<FrameInfo> index = DecodeIndexValue(EncodeIndexValue(InfoOf(*frame), 1));
    ASSERT_THAT(index, IsOk());
    ASSERT_EQ(index->robot.legs.size(), static_cast<std::size_t>(legs));
  }
}

TEST(RecordFormatTest, OddSizedImagesRoundTrip) {
  // Bit-packed edges and quads whose count is not a multiple of 8.
  const core::PreprocessedFrame frame = MakeStoredFrame("s", 1, 2, 13, 7, 5);
  const absl::StatusOr<core::PreprocessedFrame> decoded =
      DecodeFrameRecord(EncodeFrameRecord(frame), {"s", 1});
  ASSERT_THAT(decoded, IsOk());
  ExpectSameFrame(*decoded, frame);
}

TEST(RecordFormatTest, RecordIsUnderEightBytesAPixel) {
  // 3 + 4 (metres) + 0.5 + 2 / 8 bytes a pixel.
  const std::string record = EncodeFrameRecord(MakeStoredFrame("s", 1, 2, 256, 256));
  EXPECT_LT(record.size(), 256u * 256u * 8u);
}

TEST(RecordFormatTest, TwelveBitSamplesRoundTripAtTheirExtremes) {
  core::PreprocessedFrame frame = MakeStoredFrame("s", 1, 2, 5, 7);
  for (std::size_t i = 0; i < frame.frame.range_counts.size(); ++i) {
    frame.frame.range_counts[i] = i % 2 ? core::kMaxCounts12Bit : 0;
    frame.frame.reflectance[i] = static_cast<uint16_t>((i * 1237) % 4096);
  }
  frame.invalid_reason.setTo(15);
  ASSERT_THAT(ValidateForStorage(frame), IsOk());
  const absl::StatusOr<core::PreprocessedFrame> decoded =
      DecodeFrameRecord(EncodeFrameRecord(frame), {"s", 1});
  ASSERT_THAT(decoded, IsOk());
  EXPECT_EQ(decoded->frame.range_counts, frame.frame.range_counts);
  EXPECT_EQ(decoded->frame.reflectance, frame.frame.reflectance);
  EXPECT_TRUE(::locus::testing::SameBits(decoded->invalid_reason, frame.invalid_reason));
}

TEST(RecordFormatTest, ReasonsBeyondFourBitsAreRefused) {
  core::PreprocessedFrame frame = MakeStoredFrame("s", 1, 2);
  frame.invalid_reason(3, 4) = 16;
  EXPECT_THAT(ValidateForStorage(frame),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("invalid_reason")));
}

TEST(RecordFormatTest, UnknownVersionIsDataLoss) {
  std::string record = EncodeFrameRecord(MakeStoredFrame("s", 1, 2));
  record[4] = 1;
  EXPECT_THAT(DecodeFrameRecord(record, {"s", 1}),
              StatusIs(absl::StatusCode::kDataLoss, HasSubstr("version 1")));
}

TEST(RecordFormatTest, EveryFlippedByteIsDataLoss) {
  const std::string good = EncodeFrameRecord(MakeStoredFrame("s", 1, 2, 6, 5));
  for (std::size_t i = 0; i < good.size(); ++i) {
    std::string record = good;
    record[i] ^= 0x01;
    EXPECT_THAT(DecodeFrameRecord(record, {"s", 1}), StatusIs(absl::StatusCode::kDataLoss)) << i;
  }
}

TEST(RecordFormatTest, EveryTruncationIsDataLoss) {
  const std::string good = EncodeFrameRecord(MakeStoredFrame("s", 1, 2, 6, 5));
  for (std::size_t size = 0; size < good.size(); ++size) {
    EXPECT_THAT(DecodeFrameRecord(good.substr(0, size), {"s", 1}),
                StatusIs(absl::StatusCode::kDataLoss))
        << size;
  }
}

TEST(RecordFormatTest, Crc32cOfLongInputsMatchesTheBytewiseDefinition) {
  // The hardware path handles 8 bytes at a time: check odd lengths and
  // offsets against a bit-at-a-time reference.
  std::string data;
  for (int i = 0; i < 1000; ++i) data.push_back(static_cast<char>(i * 37 + 11));
  for (std::size_t length : {1u, 7u, 8u, 9u, 63u, 1000u}) {
    uint32_t crc = 0xFFFFFFFFu;
    for (std::size_t i = 0; i < length; ++i) {
      crc ^= static_cast<uint8_t>(data[i]);
      for (int bit = 0; bit < 8; ++bit) crc = (crc >> 1) ^ (0x82F63B78u & (0u - (crc & 1u)));
    }
    EXPECT_EQ(Crc32c(std::string_view(data).substr(0, length)), crc ^ 0xFFFFFFFFu) << length;
  }
}

TEST(RecordFormatTest, BadMagicIsDataLoss) {
  std::string record = EncodeFrameRecord(MakeStoredFrame("s", 1, 2));
  record[0] = 'X';
  EXPECT_THAT(DecodeFrameRecord(record, {"s", 1}),
              StatusIs(absl::StatusCode::kDataLoss, HasSubstr("magic")));
}

TEST(RecordFormatTest, KeysRoundTripAndSortByFrameIdWithinASource) {
  const FrameKey key{"scan\0ner"s, 0x0102030405060708u};
  const absl::StatusOr<FrameKey> parsed = ParseKey(RecordKey(key), kRecordTag);
  ASSERT_THAT(parsed, IsOk());
  EXPECT_EQ(*parsed, key);
  EXPECT_THAT(ParseKey(RecordKey(key), kIndexTag), StatusIs(absl::StatusCode::kDataLoss));
  EXPECT_THAT(ParseKey("r", kRecordTag), StatusIs(absl::StatusCode::kDataLoss));
  EXPECT_LT(RecordKey({"a", 255}), RecordKey({"a", 256}));
  EXPECT_LT(RecordKey({"a", 1}), RecordKey({"a", ~uint64_t{0}}));
}

TEST(RecordFormatTest, IndexValueRoundTrips) {
  FrameInfo info = InfoOf(MakeStoredFrame("scan\0ner"s, 9, -123456789012345));
  info.received_ns = 1'700'000'000'123'456'789;
  const absl::StatusOr<FrameInfo> decoded = DecodeIndexValue(EncodeIndexValue(info, 4242));
  ASSERT_THAT(decoded, IsOk());
  EXPECT_EQ(decoded->key, info.key);
  EXPECT_EQ(decoded->acquired_ns, -123456789012345);
  EXPECT_EQ(decoded->stored_bytes, 4242u);
  EXPECT_EQ(decoded->received_ns, 1'700'000'000'123'456'789);
  EXPECT_EQ(decoded->robot.body_in_world.matrix(), info.robot.body_in_world.matrix());
  EXPECT_EQ(decoded->robot.legs[3].foot_in_body_m, info.robot.legs[3].foot_in_body_m);
  EXPECT_EQ(decoded->world_in_sensor.matrix(), info.world_in_sensor.matrix());
  EXPECT_EQ(decoded->points_max_world_m, info.points_max_world_m);
  EXPECT_EQ(decoded->stats.edge_pixels, info.stats.edge_pixels);
  EXPECT_THAT(DecodeIndexValue("short"), StatusIs(absl::StatusCode::kDataLoss));
}

uint32_t Le32(std::string_view bytes, std::size_t at) {
  uint32_t value = 0;
  for (int i = 3; i >= 0; --i) value = (value << 8) | static_cast<uint8_t>(bytes[at + i]);
  return value;
}
void PutLe32(uint32_t value, std::string* bytes, std::size_t at) {
  for (int i = 0; i < 4; ++i) (*bytes)[at + i] = static_cast<char>((value >> (8 * i)) & 0xFF);
}

// Where the legs start in an info: after the source id, key, time, scanner,
// conversion and body pose.
std::size_t LegsOffset(std::string_view info) {
  return 4 + Le32(info, 0) + 8 + 8 + 2 * 4 + 2 * 8 + 4 * 8 + 12 * 8;
}

// The info as formats before leg lists wrote it: six feet and contacts, no
// count, no geometry (the frame must have six legs without geometry).
std::string WithSixFixedLegs(std::string_view info) {
  constexpr std::size_t kFootAndContact = 3 * 8 + 1;
  constexpr std::size_t kLeg = kFootAndContact + 3 * 8 + 8;
  const std::size_t at = LegsOffset(info);
  EXPECT_EQ(static_cast<uint8_t>(info[at]), 6);
  std::string old(info.substr(0, at));
  for (std::size_t leg = 0; leg < 6; ++leg)
    old += info.substr(at + 1 + leg * kLeg, kFootAndContact);
  old += info.substr(at + 1 + 6 * kLeg);
  return old;
}

// The record as format `version` (4 or 3) wrote it: six fixed legs, and for
// 3 without the receive time that ends the info.
std::string AsOldRecord(const std::string& record, uint32_t version) {
  const std::string_view payload = std::string_view(record).substr(kRecordHeaderBytes);
  const uint32_t info_bytes = Le32(payload, 0);
  std::string info = WithSixFixedLegs(payload.substr(4, info_bytes));
  if (version == 3) info.resize(info.size() - 8);
  std::string old_payload(4, '\0');
  PutLe32(static_cast<uint32_t>(info.size()), &old_payload, 0);
  old_payload += info;
  old_payload += payload.substr(4 + info_bytes);
  std::string old = record.substr(0, kRecordHeaderBytes) + old_payload;
  PutLe32(version, &old, 4);
  PutLe32(Crc32c(old_payload), &old, 8);
  return old;
}

// The index entry as version `version` (3 or 2) wrote it.
std::string AsOldIndexValue(const std::string& value, uint32_t version) {
  std::string old = value.substr(0, 16) + WithSixFixedLegs(std::string_view(value).substr(16));
  if (version == 2) old.resize(old.size() - 8);
  PutLe32(version, &old, 0);
  PutLe32(Crc32c(std::string_view(old).substr(8)), &old, 4);
  return old;
}

TEST(RecordFormatTest, RecordsAndIndexEntriesWrittenBeforeLegListsReadWithSixLegs) {
  const core::PreprocessedFrame frame = MakeStoredFrame("s", 1, 2'000'000'000, 6, 5);
  const std::string record = EncodeFrameRecord(frame, 9'000'000'000);
  const absl::StatusOr<core::PreprocessedFrame> decoded =
      DecodeFrameRecord(AsOldRecord(record, 4), {"s", 1});
  ASSERT_THAT(decoded, IsOk());
  ExpectSameFrame(*decoded, frame);
  FrameInfo info = InfoOf(frame);
  info.received_ns = 9'000'000'000;
  const absl::StatusOr<FrameInfo> old_info =
      DecodeIndexValue(AsOldIndexValue(EncodeIndexValue(info, 77), 3));
  ASSERT_THAT(old_info, IsOk());
  EXPECT_EQ(old_info->received_ns, 9'000'000'000);
  ASSERT_EQ(old_info->robot.legs.size(), 6u);
  EXPECT_EQ(old_info->robot.legs[5].foot_in_body_m, info.robot.legs[5].foot_in_body_m);
}

TEST(RecordFormatTest,
     RecordsAndIndexEntriesWrittenBeforeReceiveTimesReadWithTheirAcquisitionTime) {
  const core::PreprocessedFrame frame = MakeStoredFrame("s", 1, 2'000'000'000, 6, 5);
  const std::string record = EncodeFrameRecord(frame, 9'000'000'000);
  const absl::StatusOr<core::PreprocessedFrame> decoded =
      DecodeFrameRecord(AsOldRecord(record, 3), {"s", 1});
  ASSERT_THAT(decoded, IsOk());
  ExpectSameFrame(*decoded, frame);

  FrameInfo info = InfoOf(frame);
  info.received_ns = 9'000'000'000;
  std::string index = AsOldIndexValue(EncodeIndexValue(info, 77), 2);
  const absl::StatusOr<FrameInfo> old_info = DecodeIndexValue(index);
  ASSERT_THAT(old_info, IsOk());
  EXPECT_EQ(old_info->received_ns, 2'000'000'000);
  EXPECT_EQ(old_info->stored_bytes, 77u);
  // A version neither writes is refused.
  PutLe32(1, &index, 0);
  EXPECT_THAT(DecodeIndexValue(index),
              StatusIs(absl::StatusCode::kDataLoss, HasSubstr("version 1")));
}

}  // namespace
}  // namespace locus::storage::internal
