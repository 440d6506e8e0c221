// The raw scanner format: what is encoded decodes to the same frame, and a
// header that lies (sizes that disagree, absurd dimensions or leg counts,
// another magic or version) or samples beyond 12 bits are refused with a
// message saying which field, before any payload-sized allocation.

#include "sensor_bridge/device/raw_scan_format.h"

#include <cmath>
#include <limits>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/sensor_bridge/device/raw_scan_test_util.h"
#include "tests/support/status_matchers.h"

namespace locus::device {
namespace {

using ::locus::device::testing::MakeRawScan;
using ::locus::device::testing::Overwrite;
using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;
using ::testing::HasSubstr;

TEST(RawScanFormat, AFrameDecodesToWhatWasEncodedWithAnyNumberOfLegs) {
  for (const int legs : {0, 4, 6}) {
    const RawScan scan = MakeRawScan(9, 6, 5, legs);
    const std::string bytes = EncodeRawScan(scan);
    EXPECT_EQ(bytes.size(), kFixedHeaderBytes + kLegBytes * legs + 4 * 6 * 5);
    absl::StatusOr<RawScan> decoded = DecodeRawScan(bytes);
    ASSERT_THAT(decoded, IsOk());
    EXPECT_EQ(decoded->sequence, 9u);
    EXPECT_EQ(decoded->acquired_ns, scan.acquired_ns);
    EXPECT_EQ(decoded->scanner.rows, 6);
    EXPECT_EQ(decoded->scanner.cols, 5);
    EXPECT_EQ(decoded->scanner.azimuth_fov_rad, scan.scanner.azimuth_fov_rad);
    EXPECT_EQ(decoded->conversion.offset_m, 0.25);
    EXPECT_EQ(decoded->conversion.scale_m_per_count, scan.conversion.scale_m_per_count);
    EXPECT_EQ(decoded->conversion.ambiguity_interval_m, scan.conversion.ambiguity_interval_m);
    EXPECT_EQ(decoded->conversion.range_stddev_m, 0.02);
    EXPECT_EQ(decoded->sensor_temperature_c, 31.5);
    EXPECT_TRUE(decoded->body_in_world.isApprox(scan.body_in_world, 1e-12));
    ASSERT_EQ(decoded->legs.size(), static_cast<std::size_t>(legs));
    for (int i = 0; i < legs; ++i) {
      EXPECT_EQ(decoded->legs[i].foot_in_body_m, scan.legs[i].foot_in_body_m);
      EXPECT_EQ(decoded->legs[i].in_contact, scan.legs[i].in_contact);
    }
    EXPECT_EQ(decoded->range_counts, scan.range_counts);
    EXPECT_EQ(decoded->reflectance, scan.reflectance);
  }
}

TEST(RawScanFormat, SamplesAreLittleEndianUint16CountsThenReflectance) {
  const RawScan scan = MakeRawScan(1, 2, 2, 0);
  const std::string bytes = EncodeRawScan(scan);
  EXPECT_EQ(bytes.substr(0, 4), "LRSF");
  // Pixel 1: counts 7 = 07 00; reflectance 4088 = f8 0f.
  EXPECT_EQ(bytes[kFixedHeaderBytes + 2], '\x07');
  EXPECT_EQ(bytes[kFixedHeaderBytes + 3], '\x00');
  EXPECT_EQ(bytes[kFixedHeaderBytes + 8 + 2], '\xf8');
  EXPECT_EQ(bytes[kFixedHeaderBytes + 8 + 3], '\x0f');
}

struct Lie {
  const char* name;
  std::size_t at;
  uint64_t value;
  int bytes;
  const char* message;
};

class RawScanLies : public ::testing::TestWithParam<Lie> {};

TEST_P(RawScanLies, AreDataLossNamingTheField) {
  std::string bytes = EncodeRawScan(MakeRawScan(1));
  const Lie& lie = GetParam();
  switch (lie.bytes) {
    case 2:
      Overwrite<uint16_t>(bytes, lie.at, static_cast<uint16_t>(lie.value));
      break;
    case 4:
      Overwrite<uint32_t>(bytes, lie.at, static_cast<uint32_t>(lie.value));
      break;
    default:
      Overwrite<uint64_t>(bytes, lie.at, lie.value);
      break;
  }
  EXPECT_THAT(DecodeRawScan(bytes), StatusIs(absl::StatusCode::kDataLoss, HasSubstr(lie.message)));
  // The header alone already tells (the driver reads no further).
  if (lie.at < kFixedHeaderBytes && lie.at < 20) {
    EXPECT_THAT(RawScanHeaderBytes(bytes.substr(0, kFixedHeaderBytes)),
                StatusIs(absl::StatusCode::kDataLoss, HasSubstr(lie.message)));
  }
}

INSTANTIATE_TEST_SUITE_P(
    Header, RawScanLies,
    ::testing::Values(
        Lie{"Magic", 0, 0x46535258, 4, "no \"LRSF\" magic"},
        Lie{"LegCount", 6, 1000, 2, "leg count 1000 exceeds 64"},
        Lie{"HeaderSize", 8, 4096, 4, "header size 4096 bytes, but 6 legs make it 344"},
        Lie{"PayloadSize", 12, 0xffffffff, 4, "payload size 4294967295 bytes, but 6 x 5"},
        Lie{"RowsZero", 16, 0, 2, "rows = 0, outside [2, 4096]"},
        Lie{"ColsHuge", 18, 60000, 2, "cols = 60000, outside [2, 4096]"},
        Lie{"Dims", 16, 7, 2, "payload size 120 bytes, but 7 x 5 pixels make it 140"},
        Lie{"Fov", 24, 0, 8, "azimuth_fov_rad"}, Lie{"Scale", 48, 0, 8, "scale_m_per_count"},
        Lie{"Rotation", 120, 0, 8, "not a unit quaternion"},
        Lie{"Temperature", 88, 0x7ff8000000000000, 8, "sensor temperature is not finite"},
        Lie{"Foot", 152, 0x7ff0000000000000, 8, "leg 0: foot position is not finite"},
        Lie{"Counts", 344, 4096, 2, "range sample 0 is 4096, above 12 bits"},
        Lie{"Reflectance", 344 + 60 + 4, 65535, 2, "reflectance sample 2 is 65535"}),
    [](const ::testing::TestParamInfo<Lie>& info) { return info.param.name; });

TEST(RawScanFormat, AnotherVersionIsFailedPrecondition) {
  std::string bytes = EncodeRawScan(MakeRawScan(1));
  Overwrite<uint16_t>(bytes, 4, 2);
  EXPECT_THAT(DecodeRawScan(bytes),
              StatusIs(absl::StatusCode::kFailedPrecondition, HasSubstr("format version 2")));
}

TEST(RawScanFormat, ABufferShorterOrLongerThanDeclaredIsDataLoss) {
  const std::string bytes = EncodeRawScan(MakeRawScan(1));
  EXPECT_THAT(DecodeRawScan(bytes.substr(0, 100)),
              StatusIs(absl::StatusCode::kDataLoss, HasSubstr("shorter than 152")));
  EXPECT_THAT(DecodeRawScan(bytes.substr(0, 200)),
              StatusIs(absl::StatusCode::kDataLoss, HasSubstr("declared header of 344")));
  EXPECT_THAT(
      DecodeRawScan(bytes.substr(0, bytes.size() - 1)),
      StatusIs(absl::StatusCode::kDataLoss, HasSubstr("payload of 119 bytes, declared 120")));
  EXPECT_THAT(DecodeRawScan(bytes + "x"),
              StatusIs(absl::StatusCode::kDataLoss, HasSubstr("payload of 121 bytes")));
}

}  // namespace
}  // namespace locus::device
