#include "storage/internal/record_format.h"

#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/proto/test_frames.h"
#include "tests/support/status_matchers.h"

namespace locus::storage::internal {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::MakeTestFrame;
using ::locus::testing::StatusIs;
using ::testing::HasSubstr;
using namespace std::string_literals;

TEST(RecordFormatTest, Crc32cMatchesTheStandardCheckValue) {
  EXPECT_EQ(Crc32c("123456789"), 0xE3069283u);
  EXPECT_EQ(Crc32c(""), 0u);
}

TEST(RecordFormatTest, HeaderIsMagicVersionChecksum) {
  const std::string record = EncodeFrameRecord(MakeTestFrame("s", 1, 2));
  ASSERT_GT(record.size(), kRecordHeaderBytes);
  EXPECT_EQ(record.substr(0, 4), "LCF1");
  EXPECT_EQ(record.substr(4, 4), std::string("\x01\x00\x00\x00", 4));
  const uint32_t crc = Crc32c(std::string_view(record).substr(kRecordHeaderBytes));
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(static_cast<uint8_t>(record[8 + i]), (crc >> (8 * i)) & 0xFF);
  }
}

TEST(RecordFormatTest, RecordRoundTrips) {
  const core::RangeFrame frame = MakeTestFrame("s", 1, 2);
  const absl::StatusOr<core::RangeFrame> decoded =
      DecodeFrameRecord(EncodeFrameRecord(frame), {"s", 1});
  ASSERT_THAT(decoded, IsOk());
  EXPECT_EQ(decoded->range_counts, frame.range_counts);
  EXPECT_EQ(decoded->acquired_ns, 2);
}

TEST(RecordFormatTest, UnknownVersionIsDataLoss) {
  std::string record = EncodeFrameRecord(MakeTestFrame("s", 1, 2));
  record[4] = 2;
  EXPECT_THAT(DecodeFrameRecord(record, {"s", 1}),
              StatusIs(absl::StatusCode::kDataLoss, HasSubstr("version 2")));
}

TEST(RecordFormatTest, BadMagicIsDataLoss) {
  std::string record = EncodeFrameRecord(MakeTestFrame("s", 1, 2));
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
  EXPECT_EQ(DecodeIndexValue(EncodeIndexValue(-123456789012345)).value(), -123456789012345);
  EXPECT_THAT(DecodeIndexValue("short"), StatusIs(absl::StatusCode::kDataLoss));
}

}  // namespace
}  // namespace locus::storage::internal
