// The device source over the TCP driver and a scripted acquisition unit: a
// frame is tagged with the bridge's source id and calibration and the
// unit's robot state (sensor_in_world composed), a whole frame that is not
// valid is reported and dropped, and the source ends after max_frames.

#include "sensor_bridge/bridge/device_frame_source.h"

#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sensor_bridge/device/raw_scan_format.h"
#include "sensor_bridge/device/tcp_scanner_driver.h"
#include "tests/sensor_bridge/device/raw_scan_test_util.h"
#include "tests/sensor_bridge/device/scripted_unit.h"
#include "tests/support/status_matchers.h"

namespace locus::bridge {
namespace {

using ::locus::device::testing::MakeRawScan;
using ::locus::device::testing::ScriptedUnit;
using ::locus::testing::IsOk;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

TEST(DeviceFrameSource, TagsWholeValidFramesDropsInvalidOnesAndEndsAfterMaxFrames) {
  device::RawScan too_hot = MakeRawScan(1);
  too_hot.sensor_temperature_c = 500.0;
  ScriptedUnit unit({{device::EncodeRawScan(too_hot) + device::EncodeRawScan(MakeRawScan(2))}});
  device::TcpScannerOptions driver_options;
  driver_options.address = unit.address();
  auto driver = device::TcpScannerDriver::Create(driver_options);
  ASSERT_THAT(driver, IsOk());
  DeviceSourceOptions options;
  options.source_id = "unit-test";
  options.sensor_in_body =
      core::PoseFromTranslationRpy(Eigen::Vector3d(0.4, 0.0, 1.2), 0.0, 0.9, 0.0);
  options.max_frames = 1;
  std::vector<std::string> dropped;
  options.on_invalid_frame = [&dropped](const absl::Status& s) {
    dropped.emplace_back(s.message());
  };
  auto source = DeviceFrameSource::Create(*std::move(driver), options);
  ASSERT_THAT(source, IsOk());

  auto frame = (*source)->Next();
  ASSERT_THAT(frame, IsOk());
  ASSERT_TRUE(frame->has_value());
  const device::RawScan sent = MakeRawScan(2);
  EXPECT_EQ((*frame)->source_id, "unit-test");
  EXPECT_EQ((*frame)->frame_id, 2u);
  EXPECT_EQ((*frame)->acquired_ns, sent.acquired_ns);
  EXPECT_EQ((*frame)->range_counts, sent.range_counts);
  EXPECT_EQ((*frame)->reflectance, sent.reflectance);
  EXPECT_TRUE((*frame)->sensor_in_body.isApprox(options.sensor_in_body));
  EXPECT_TRUE(
      (*frame)->sensor_in_world.isApprox(sent.body_in_world * options.sensor_in_body, 1e-12));
  EXPECT_THAT(core::ValidateNewFrame(**frame), IsOk());
  EXPECT_EQ((*source)->invalid_frames(), 1);
  EXPECT_THAT(dropped, ElementsAre(AllOf(HasSubstr("scanner frame 1 dropped: "),
                                         HasSubstr("sensor_temperature_c"))));
  auto end = (*source)->Next();
  ASSERT_THAT(end, IsOk());
  EXPECT_FALSE(end->has_value());
}

TEST(DeviceFrameSource, RefusesABadSourceIdOrFrameCountNamingTheFlag) {
  device::TcpScannerOptions driver_options;
  driver_options.address = "127.0.0.1:9";
  DeviceSourceOptions options;
  options.source_id = "no spaces";
  EXPECT_THAT(
      DeviceFrameSource::Create(*device::TcpScannerDriver::Create(driver_options), options),
      locus::testing::StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--source-id")));
  options.source_id = "ok";
  options.max_frames = -1;
  EXPECT_THAT(
      DeviceFrameSource::Create(*device::TcpScannerDriver::Create(driver_options), options),
      locus::testing::StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--max-frames")));
}

}  // namespace
}  // namespace locus::bridge
