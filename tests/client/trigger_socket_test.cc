// The walking system's trigger endpoint (sensor_bridge/bridge/
// trigger_socket.h) called from other threads over its Unix socket, with
// the trigger answered by a stand-in acquisition loop. The real bridge's
// endpoint, called from another process, is in tests/integration/
// bridge_delivery_test.cc.

#include "sensor_bridge/bridge/trigger_socket.h"

#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sensor_bridge/bridge/acquisition_trigger.h"
#include "tests/storage/temp_dir.h"
#include "tests/support/status_matchers.h"

namespace locus::bridge {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;
using ::testing::HasSubstr;
using ::testing::StartsWith;

// Answers each request "test/<n>" until `frames` were taken, then ends the
// source as the bridge does.
class StandInAcquisition {
 public:
  StandInAcquisition(AcquisitionTrigger& trigger, int frames) {
    thread_ = std::thread([&trigger, frames, this] {
      for (int n = 1; n <= frames; ++n) {
        const std::optional<uint64_t> ticket = trigger.Wait();
        if (!ticket.has_value()) return;
        taken_ = n;
        trigger.Complete(*ticket, absl::StrCat("test/", n));
      }
      trigger.Close(absl::FailedPreconditionError("the source has no more frames"));
    });
  }
  ~StandInAcquisition() { thread_.join(); }
  int taken() const { return taken_.load(); }

 private:
  std::atomic<int> taken_{0};
  std::thread thread_;
};

class TriggerSocketTest : public ::testing::Test {
 protected:
  std::string Path() const { return dir_.path() + "/trigger.sock"; }
  testing::TempDir dir_;
};

TEST_F(TriggerSocketTest, EachMoveCompleteFromAnotherThreadTakesOneFrame) {
  AcquisitionTrigger trigger;
  absl::StatusOr<std::unique_ptr<TriggerSocket>> socket = TriggerSocket::Listen(Path(), trigger);
  ASSERT_THAT(socket, IsOk());
  struct stat info {};
  ASSERT_EQ(::stat(Path().c_str(), &info), 0);
  EXPECT_TRUE(S_ISSOCK(info.st_mode));
  EXPECT_EQ(info.st_mode & 0777, 0600u);
  {
    StandInAcquisition acquisition(trigger, 3);
    std::vector<std::string> answers;
    std::thread walking_system([&] {
      for (int move = 0; move < 4; ++move) {
        absl::StatusOr<std::string> answer = SendMoveComplete(Path(), absl::Seconds(10));
        answers.push_back(answer.ok() ? *answer : answer.status().ToString());
      }
    });
    walking_system.join();
    ASSERT_EQ(answers.size(), 4u);
    EXPECT_EQ(answers[0], "acquired test/1");
    EXPECT_EQ(answers[1], "acquired test/2");
    EXPECT_EQ(answers[2], "acquired test/3");
    EXPECT_EQ(answers[3], "error FAILED_PRECONDITION: the source has no more frames");
    EXPECT_EQ(acquisition.taken(), 3);
  }
  EXPECT_EQ(trigger.requests(), 3);
  socket->reset();
  EXPECT_NE(::access(Path().c_str(), F_OK), 0) << "the socket file is removed";
}

TEST_F(TriggerSocketTest, MovesOnOneConnectionAreAnsweredInOrderAndBadLinesNamed) {
  AcquisitionTrigger trigger;
  absl::StatusOr<std::unique_ptr<TriggerSocket>> socket = TriggerSocket::Listen(Path(), trigger);
  ASSERT_THAT(socket, IsOk());
  StandInAcquisition acquisition(trigger, 2);
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::strncpy(address.sun_path, Path().c_str(), sizeof(address.sun_path) - 1);
  ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)), 0);
  const std::string lines = "move-complete\r\n\nwalk faster\nmove-complete\n";
  ASSERT_EQ(::write(fd, lines.data(), lines.size()), static_cast<ssize_t>(lines.size()));
  std::string answers;
  char buffer[256];
  while (std::count(answers.begin(), answers.end(), '\n') < 3) {
    const ssize_t n = ::read(fd, buffer, sizeof(buffer));
    ASSERT_GT(n, 0) << answers;
    answers.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fd);
  EXPECT_EQ(answers,
            "acquired test/1\n"
            "error INVALID_ARGUMENT: unknown command \"walk faster\" (expected move-complete)\n"
            "acquired test/2\n");
}

TEST_F(TriggerSocketTest, ATriggerClosedByTheBridgeAnswersWhy) {
  AcquisitionTrigger trigger;
  absl::StatusOr<std::unique_ptr<TriggerSocket>> socket = TriggerSocket::Listen(Path(), trigger);
  ASSERT_THAT(socket, IsOk());
  trigger.Close(absl::FailedPreconditionError("the bridge is stopping"));
  const absl::StatusOr<std::string> answer = SendMoveComplete(Path(), absl::Seconds(10));
  ASSERT_THAT(answer, IsOk());
  EXPECT_EQ(*answer, "error FAILED_PRECONDITION: the bridge is stopping");
}

TEST_F(TriggerSocketTest, NothingListeningIsUnavailableAndBadPathsAreRefused) {
  EXPECT_THAT(SendMoveComplete(Path(), absl::Seconds(1)),
              StatusIs(absl::StatusCode::kUnavailable, HasSubstr(Path())));
  AcquisitionTrigger trigger;
  EXPECT_THAT(TriggerSocket::Listen(std::string(200, 'x'), trigger),
              StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("--trigger-socket")));
  const std::string regular = dir_.path() + "/file";
  std::fclose(std::fopen(regular.c_str(), "w"));
  EXPECT_THAT(TriggerSocket::Listen(regular, trigger),
              StatusIs(absl::StatusCode::kFailedPrecondition, HasSubstr("not a socket")));
}

TEST(AcquisitionTriggerTest, PostDoesNotPileRequestsUpAndFireIsBounded) {
  AcquisitionTrigger trigger;
  EXPECT_TRUE(trigger.Post());
  EXPECT_FALSE(trigger.Post()) << "one is waiting already";
  ASSERT_TRUE(trigger.Wait().has_value());
  std::vector<std::thread> waiters;
  for (int i = 0; i < kMaxPendingTriggers; ++i)
    waiters.emplace_back([&] { trigger.Fire().IgnoreError(); });
  while (trigger.requests() < 1 + kMaxPendingTriggers) absl::SleepFor(absl::Milliseconds(1));
  EXPECT_THAT(trigger.Fire(), StatusIs(absl::StatusCode::kResourceExhausted));
  trigger.Close(absl::FailedPreconditionError("done"));
  for (std::thread& waiter : waiters) waiter.join();
}

TEST(AcquisitionTriggerTest, ThePeriodPostsRequestsAtItsRate) {
  AcquisitionTrigger trigger;
  int taken = 0;
  const absl::Time start = absl::Now();
  {
    PeriodicTrigger periodic(trigger, absl::Milliseconds(20));
    while (taken < 5 && trigger.Wait().has_value()) ++taken;
  }
  EXPECT_EQ(taken, 5);
  EXPECT_GE(absl::Now() - start, absl::Milliseconds(80));  // requests 0, 20, 40, 60 and 80 ms in
}

}  // namespace
}  // namespace locus::bridge
