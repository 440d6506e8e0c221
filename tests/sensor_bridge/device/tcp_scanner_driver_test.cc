// The TCP scanner driver against a scripted acquisition unit on a real
// loopback socket: whole frames come through; a connection dropped
// mid-frame, a frame cut short, a header that lies or a stalled link is
// reported, the partial frame is thrown away, and the driver reconnects and
// goes on with the next whole frame.

#include "sensor_bridge/device/tcp_scanner_driver.h"

#include <string>
#include <vector>

#include "absl/time/clock.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/sensor_bridge/device/raw_scan_test_util.h"
#include "tests/sensor_bridge/device/scripted_unit.h"
#include "tests/support/status_matchers.h"

namespace locus::device {
namespace {

using ::locus::device::testing::MakeRawScan;
using ::locus::device::testing::Overwrite;
using ::locus::device::testing::ScriptedUnit;
using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

struct Reported {
  std::vector<std::string> problems;
};

TcpScannerOptions QuickOptions(const std::string& address, Reported& reported) {
  TcpScannerOptions options;
  options.address = address;
  options.io_timeout = absl::Milliseconds(300);
  options.initial_backoff = absl::Milliseconds(10);
  options.max_backoff = absl::Milliseconds(40);
  options.give_up_after = absl::Seconds(5);
  options.on_problem = [&reported](const absl::Status& problem, absl::Duration) {
    reported.problems.emplace_back(problem.message());
  };
  return options;
}

TEST(TcpScannerDriver, RidesOutACutFrameAndALyingHeaderAndDeliversOnlyWholeFrames) {
  const std::string frame_1 = EncodeRawScan(MakeRawScan(1));
  const std::string frame_2 = EncodeRawScan(MakeRawScan(2));
  std::string lying_3 = EncodeRawScan(MakeRawScan(3));
  Overwrite<uint32_t>(lying_3, 12, 1u << 31);  // payload size: 2 GiB
  const std::string frame_4 = EncodeRawScan(MakeRawScan(4));
  ScriptedUnit unit({{frame_1 + frame_2.substr(0, 200)}, {lying_3}, {frame_4}});
  Reported reported;
  auto driver = TcpScannerDriver::Create(QuickOptions(unit.address(), reported));
  ASSERT_THAT(driver, IsOk());

  auto first = (*driver)->NextScan();
  ASSERT_THAT(first, IsOk());
  EXPECT_EQ(first->sequence, 1u);
  EXPECT_EQ(first->range_counts, MakeRawScan(1).range_counts);
  auto next = (*driver)->NextScan();
  ASSERT_THAT(next, IsOk());
  EXPECT_EQ(next->sequence, 4u);
  EXPECT_EQ(next->reflectance, MakeRawScan(4).reflectance);

  EXPECT_THAT(
      reported.problems,
      ElementsAre(HasSubstr("the scanner closed the connection after 200 bytes of a "
                            "frame; the partial frame is dropped"),
                  HasSubstr("payload size 2147483648 bytes, but 6 x 5 pixels make it 120")));
  EXPECT_EQ((*driver)->connections(), 3);
  EXPECT_EQ((*driver)->partial_frames_dropped(), 2);
}

TEST(TcpScannerDriver, AStalledLinkIsDroppedAfterTheIoTimeout) {
  const std::string frame_1 = EncodeRawScan(MakeRawScan(1));
  const std::string frame_2 = EncodeRawScan(MakeRawScan(2));
  ScriptedUnit unit({{frame_1.substr(0, 50), true}, {frame_2}});
  Reported reported;
  auto driver = TcpScannerDriver::Create(QuickOptions(unit.address(), reported));
  ASSERT_THAT(driver, IsOk());
  auto scan = (*driver)->NextScan();
  ASSERT_THAT(scan, IsOk());
  EXPECT_EQ(scan->sequence, 2u);
  EXPECT_THAT(reported.problems,
              ElementsAre(HasSubstr("no data for 300ms after 50 bytes of a frame")));
}

TEST(TcpScannerDriver, ALinkSilentBetweenFramesIsNoProblem) {
  // A triggered scanner says nothing until the next body move ends: longer
  // than the 300 ms io_timeout here.
  ScriptedUnit unit({{EncodeRawScan(MakeRawScan(1)), false, absl::Milliseconds(800)}});
  Reported reported;
  auto driver = TcpScannerDriver::Create(QuickOptions(unit.address(), reported));
  ASSERT_THAT(driver, IsOk());
  auto scan = (*driver)->NextScan();
  ASSERT_THAT(scan, IsOk());
  EXPECT_EQ(scan->sequence, 1u);
  EXPECT_THAT(reported.problems, ::testing::IsEmpty());
  EXPECT_EQ((*driver)->connections(), 1);
}

TEST(TcpScannerDriver, GivesUpUnavailableWhenNoScannerAnswers) {
  int port = 0;
  {
    ScriptedUnit gone({});
    port = std::stoi(gone.address().substr(10));
  }
  Reported reported;
  TcpScannerOptions options = QuickOptions("127.0.0.1:" + std::to_string(port), reported);
  options.give_up_after = absl::Milliseconds(300);
  auto driver = TcpScannerDriver::Create(options);
  ASSERT_THAT(driver, IsOk());
  EXPECT_THAT((*driver)->NextScan(),
              StatusIs(absl::StatusCode::kUnavailable,
                       HasSubstr("no whole frame from the scanner at 127.0.0.1:")));
  EXPECT_FALSE(reported.problems.empty());
  EXPECT_THAT(reported.problems.front(), HasSubstr("Connection refused"));
}

TEST(TcpScannerDriver, RefusesAnAddressWithoutAPort) {
  TcpScannerOptions options;
  options.address = "localhost";
  EXPECT_THAT(TcpScannerDriver::Create(options),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--device")));
}

}  // namespace
}  // namespace locus::device
