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
  EXPECT_EQ(record.substr(4, 4), std::string("\x04\x00\x00\x00", 4));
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

// The record as format 3 wrote it: the same, without the receive time that
// ends the info, under version 3.
std::string WithoutReceiveTime(const std::string& record) {
  const std::string_view payload = std::string_view(record).substr(kRecordHeaderBytes);
  const uint32_t info_bytes = Le32(payload, 0);
  std::string old_payload(4, '\0');
  PutLe32(info_bytes - 8, &old_payload, 0);
  old_payload += payload.substr(4, info_bytes - 8);
  old_payload += payload.substr(4 + info_bytes);
  std::string old = record.substr(0, kRecordHeaderBytes) + old_payload;
  PutLe32(3, &old, 4);
  PutLe32(Crc32c(old_payload), &old, 8);
  return old;
}

TEST(RecordFormatTest, RecordsAndIndexEntriesWrittenBeforeReceiveTimesReadWithTheirAcquisitionTime) {
  const core::PreprocessedFrame frame = MakeStoredFrame("s", 1, 2'000'000'000, 6, 5);
  const std::string record = EncodeFrameRecord(frame, 9'000'000'000);
  const absl::StatusOr<core::PreprocessedFrame> decoded =
      DecodeFrameRecord(WithoutReceiveTime(record), {"s", 1});
  ASSERT_THAT(decoded, IsOk());
  ExpectSameFrame(*decoded, frame);

  FrameInfo info = InfoOf(frame);
  info.received_ns = 9'000'000'000;
  std::string index = EncodeIndexValue(info, 77);
  index.resize(index.size() - 8);
  PutLe32(2, &index, 0);
  PutLe32(Crc32c(std::string_view(index).substr(8)), &index, 4);
  const absl::StatusOr<FrameInfo> old_info = DecodeIndexValue(index);
  ASSERT_THAT(old_info, IsOk());
  EXPECT_EQ(old_info->received_ns, 2'000'000'000);
  EXPECT_EQ(old_info->stored_bytes, 77u);
  // A version neither writes is refused.
  PutLe32(1, &index, 0);
  EXPECT_THAT(DecodeIndexValue(index), StatusIs(absl::StatusCode::kDataLoss, HasSubstr("version 1")));
}

}  // namespace
}  // namespace locus::storage::internal
