// The bridge's delivery (locus_bridge_lib: FrameDeliverer, and BridgeRun
// taking a source's frames through a memory spool) against a scripted
// in-process service: retries without losing frames.

#include <atomic>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <thread>
#include <vector>

#include "absl/time/time.h"
#include "core/range_frame.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sensor_bridge/bridge/acquisition_trigger.h"
#include "sensor_bridge/bridge/bridge_run.h"
#include "sensor_bridge/bridge/frame_delivery.h"
#include "sensor_bridge/bridge/frame_source.h"
#include "sensor_bridge/bridge/frame_spool.h"
#include "tests/client/fake_terrain_map_service.h"
#include "tests/support/status_matchers.h"

namespace locus::bridge {
namespace {

using ::locus::testing::FakeServer;
using ::locus::testing::FakeTerrainMapService;
using ::locus::testing::IsOk;
using ::locus::testing::SmallFrame;
using ::locus::testing::StatusIs;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

// Frames 1..n, then optionally an error.
class VectorSource : public FrameSource {
 public:
  explicit VectorSource(int n, absl::Status error_at_end = absl::OkStatus())
      : error_(error_at_end) {
    for (int i = 1; i <= n; ++i) frames_.push_back(SmallFrame(i));
  }
  absl::StatusOr<std::optional<core::RangeFrame>> Next() override {
    if (frames_.empty()) {
      if (!error_.ok()) return error_;
      return std::nullopt;
    }
    core::RangeFrame frame = std::move(frames_.front());
    frames_.pop_front();
    return std::optional<core::RangeFrame>(std::move(frame));
  }

 private:
  std::deque<core::RangeFrame> frames_;
  absl::Status error_;
};

DeliveryOptions FastOptions() {
  DeliveryOptions options;
  options.max_attempts = 4;
  options.initial_backoff = absl::Milliseconds(5);
  options.max_backoff = absl::Milliseconds(20);
  options.uploader.ack_timeout = absl::Seconds(5);
  return options;
}

// What a run of a source's frames through a memory spool came to.
struct RunSummary {
  absl::Status stopped;
  BridgeCounters counters;
};

// Takes every frame of `source` (free-running) and delivers it.
RunSummary RunAll(FrameSource& source, FrameDeliverer& deliverer,
                  std::function<void(const FrameOutcome&)> on_frame) {
  absl::StatusOr<std::unique_ptr<FrameSpool>> spool = FrameSpool::Open({});
  EXPECT_THAT(spool, IsOk());
  AcquisitionTrigger trigger;
  BridgeRunOptions options;
  options.free_running = true;
  options.on_frame = std::move(on_frame);
  BridgeRun run(source, **spool, deliverer, trigger, options);
  run.Start();
  RunSummary summary;
  summary.stopped = run.Wait();
  summary.counters = run.counters();
  return summary;
}

class DeliveryTest : public ::testing::Test {
 protected:
  std::unique_ptr<FrameDeliverer> Deliverer(DeliveryOptions options = FastOptions()) {
    auto deliverer = FrameDeliverer::Create(server_.channel(), options);
    EXPECT_THAT(deliverer, IsOk());
    return deliverer.ok() ? *std::move(deliverer) : nullptr;
  }
  FakeServer server_;
  FakeTerrainMapService& service() { return server_.service(); }
};

TEST_F(DeliveryTest, DeliversEveryFrameOnOneStream) {
  VectorSource source(5);
  auto deliverer = Deliverer();
  std::vector<uint64_t> acked;
  const RunSummary summary = RunAll(source, *deliverer, [&](const FrameOutcome& o) {
    EXPECT_THAT(o.result, IsOk());
    EXPECT_EQ(o.attempts, 1);
    acked.push_back(o.frame_id);
  });
  EXPECT_THAT(deliverer->Close(), IsOk());
  EXPECT_THAT(summary.stopped, IsOk());
  EXPECT_EQ(summary.counters.acquired, 5);
  EXPECT_EQ(summary.counters.acked, 5);
  EXPECT_EQ(summary.counters.sent, 5);
  EXPECT_EQ(summary.counters.duplicates, 0);
  EXPECT_EQ(summary.counters.retries, 0);
  EXPECT_EQ(summary.counters.spooled, 0);
  EXPECT_THAT(acked, ElementsAre(1, 2, 3, 4, 5));
  EXPECT_EQ(service().streams(), 1);
}

TEST_F(DeliveryTest, BrokenStreamIsReopenedAndTheUnackedFrameResent) {
  // Frame 3 is stored, then the stream drops before its ack.
  service().SetScript(3, FakeTerrainMapService::Script::kDropStreamOnce);
  VectorSource source(5);
  auto deliverer = Deliverer();
  std::vector<bool> duplicate(6, false);
  const RunSummary summary = RunAll(source, *deliverer, [&](const FrameOutcome& o) {
    ASSERT_THAT(o.result, IsOk());
    duplicate[o.frame_id] = o.result->duplicate();
    EXPECT_EQ(o.attempts, o.frame_id == 3 ? 2 : 1);
  });
  EXPECT_THAT(summary.stopped, IsOk());
  EXPECT_EQ(summary.counters.acked, 5);
  EXPECT_EQ(summary.counters.duplicates, 1);
  EXPECT_TRUE(duplicate[3]);  // stored before the drop: the re-send changed nothing
  EXPECT_EQ(summary.counters.retries, 1);
  EXPECT_EQ(summary.counters.sent, 6);
  EXPECT_EQ(deliverer->streams_opened(), 2);
  EXPECT_EQ(service().stored().size(), 5u);
  EXPECT_THAT(service().received(), ElementsAre(1, 2, 3, 3, 4, 5));
}

TEST_F(DeliveryTest, MissingAckIsRetriedOnANewStream) {
  service().SetScript(2, FakeTerrainMapService::Script::kStallOnce);
  DeliveryOptions options = FastOptions();
  options.uploader.ack_timeout = absl::Milliseconds(200);
  VectorSource source(3);
  auto deliverer = Deliverer(options);
  const RunSummary summary = RunAll(source, *deliverer, nullptr);
  EXPECT_THAT(summary.stopped, IsOk());
  EXPECT_EQ(summary.counters.acked, 3);
  EXPECT_EQ(summary.counters.retries, 1);
  EXPECT_EQ(service().stored().size(), 3u);
}

TEST_F(DeliveryTest, PushBackIsRetriedOnTheSameStream) {
  service().SetScript(2, FakeTerrainMapService::Script::kPushBackOnce);
  VectorSource source(3);
  auto deliverer = Deliverer();
  const RunSummary summary = RunAll(source, *deliverer, nullptr);
  EXPECT_THAT(summary.stopped, IsOk());
  EXPECT_EQ(summary.counters.acked, 3);
  EXPECT_EQ(summary.counters.retries, 1);
  EXPECT_EQ(deliverer->streams_opened(), 1);
  EXPECT_THAT(service().received(), ElementsAre(1, 2, 2, 3));
}

TEST_F(DeliveryTest, RefusedFrameIsCountedNotRetriedAndTheRunGoesOn) {
  service().SetScript(2, FakeTerrainMapService::Script::kRefuse);
  VectorSource source(4);
  auto deliverer = Deliverer();
  std::vector<absl::StatusCode> codes;
  const RunSummary summary = RunAll(source, *deliverer, [&](const FrameOutcome& o) {
    codes.push_back(o.result.status().code());
  });
  EXPECT_THAT(summary.stopped, IsOk());
  EXPECT_EQ(summary.counters.acquired, 4);
  EXPECT_EQ(summary.counters.acked, 3);
  EXPECT_EQ(summary.counters.refused, 1);
  EXPECT_EQ(summary.counters.lost(), 1);
  EXPECT_EQ(summary.counters.retries, 0);
  EXPECT_THAT(codes, ElementsAre(absl::StatusCode::kOk, absl::StatusCode::kInvalidArgument,
                                 absl::StatusCode::kOk, absl::StatusCode::kOk));
  EXPECT_THAT(service().received(), ElementsAre(1, 2, 3, 4));
}

TEST_F(DeliveryTest, PushBackOutlastingTheTriesStopsTheRunNamingTheCauseOfEachRetry) {
  service().SetScript(2, FakeTerrainMapService::Script::kCannotWrite);
  DeliveryOptions options = FastOptions();
  std::vector<RetryNotice> notices;
  options.on_retry = [&](const RetryNotice& notice) { notices.push_back(notice); };
  VectorSource source(4);
  auto deliverer = Deliverer(options);
  const RunSummary summary = RunAll(source, *deliverer, nullptr);
  // Frame 3 is never sent: the store that refused 2 would refuse it too.
  // Frame 2 and any taken after it wait in the spool.
  EXPECT_THAT(summary.stopped,
              StatusIs(absl::StatusCode::kUnavailable,
                       HasSubstr("frame test/2 not delivered after 4 attempts: the store cannot "
                                 "write: File too large")));
  EXPECT_EQ(summary.counters.acked, 1);
  EXPECT_EQ(summary.counters.refused, 0);
  EXPECT_EQ(summary.counters.spooled, summary.counters.acquired - 1);
  EXPECT_THAT(service().received(), ElementsAre(1, 2, 2, 2, 2));
  ASSERT_EQ(notices.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(notices[i].frame_id, 2u);
    EXPECT_EQ(notices[i].next_attempt, i + 2);
    EXPECT_THAT(notices[i].cause,
                StatusIs(absl::StatusCode::kUnavailable, HasSubstr("the store cannot write")));
  }
  EXPECT_EQ(notices[0].wait, absl::Milliseconds(5));
  EXPECT_EQ(notices[2].wait, absl::Milliseconds(20));
}

TEST_F(DeliveryTest, TheSimulatedWalkingSystemTriggersEachFrameAtItsRate) {
  VectorSource source(5);
  auto deliverer = Deliverer();
  absl::StatusOr<std::unique_ptr<FrameSpool>> spool = FrameSpool::Open({});
  ASSERT_THAT(spool, IsOk());
  AcquisitionTrigger trigger;
  BridgeRun run(source, **spool, *deliverer, trigger, {});
  const absl::Time start = absl::Now();
  run.Start();
  {
    SimulatedWalkingSystem walker(trigger, 20.0);
    EXPECT_THAT(run.Wait(), IsOk());
  }
  // Move i completes no earlier than start + i / 20 s: the fifth at 200 ms.
  EXPECT_GE(absl::Now() - start, absl::Milliseconds(200));
  EXPECT_EQ(run.counters().acked, 5);
  EXPECT_EQ(trigger.requests(), 6);  // the sixth was answered "no more frames"
}

TEST_F(DeliveryTest, StopCancelsTheDeliveryInProgressAndTheFramesStaySpooled) {
  auto channel = grpc::CreateChannel("127.0.0.1:1", grpc::InsecureChannelCredentials());
  DeliveryOptions options = FastOptions();
  options.max_attempts = 0;  // no limit
  options.uploader.wait_for_ready = false;
  std::atomic<int> retries{0};
  options.on_retry = [&retries](const RetryNotice&) { ++retries; };
  auto deliverer = FrameDeliverer::Create(channel, options);
  ASSERT_THAT(deliverer, IsOk());
  VectorSource source(3);
  absl::StatusOr<std::unique_ptr<FrameSpool>> spool = FrameSpool::Open({});
  ASSERT_THAT(spool, IsOk());
  AcquisitionTrigger trigger;
  BridgeRunOptions run_options;
  run_options.free_running = true;
  BridgeRun run(source, **spool, **deliverer, trigger, run_options);
  run.Start();
  while (retries < 2) absl::SleepFor(absl::Milliseconds(5));
  const absl::Time stop = absl::Now();
  run.Stop();
  EXPECT_THAT(run.Wait(), IsOk());
  EXPECT_LT(absl::Now() - stop, absl::Seconds(2));
  EXPECT_TRUE(run.stopped_by_request());
  EXPECT_EQ(run.counters().acked, 0);
  EXPECT_EQ(run.counters().spooled, run.counters().acquired);
}

TEST(FrameDelivererCancel, ACancelledDeliveryReturnsCancelledSoon) {
  auto channel = grpc::CreateChannel("127.0.0.1:1", grpc::InsecureChannelCredentials());
  DeliveryOptions options = FastOptions();
  options.max_attempts = 0;
  options.jitter = 0.5;
  auto deliverer = FrameDeliverer::Create(channel, options);
  ASSERT_THAT(deliverer, IsOk());
  std::thread canceller([&] {
    absl::SleepFor(absl::Milliseconds(300));
    (*deliverer)->Cancel();
  });
  EXPECT_THAT((*deliverer)->Deliver(SmallFrame(1)), StatusIs(absl::StatusCode::kCancelled));
  canceller.join();
  EXPECT_THAT((*deliverer)->Deliver(SmallFrame(2)), StatusIs(absl::StatusCode::kCancelled));
}

TEST_F(DeliveryTest, UnreachableServerStopsAfterMaxAttempts) {
  auto channel = grpc::CreateChannel("127.0.0.1:1", grpc::InsecureChannelCredentials());
  DeliveryOptions options = FastOptions();
  options.max_attempts = 3;
  options.uploader.ack_timeout = absl::Milliseconds(300);
  options.uploader.wait_for_ready = false;
  auto deliverer = FrameDeliverer::Create(channel, options);
  ASSERT_THAT(deliverer, IsOk());
  VectorSource source(3);
  const RunSummary summary = RunAll(source, **deliverer, nullptr);
  EXPECT_THAT(summary.stopped,
              StatusIs(absl::StatusCode::kUnavailable, HasSubstr("after 3 attempts")));
  EXPECT_EQ(summary.counters.acked, 0);
  EXPECT_EQ(summary.counters.retries, 2);  // the run stops at the first undeliverable frame
}

TEST_F(DeliveryTest, SourceErrorStopsTheRunAfterTheFramesBeforeIt) {
  VectorSource source(2, absl::DataLossError("log truncated"));
  auto deliverer = Deliverer();
  const RunSummary summary = RunAll(source, *deliverer, nullptr);
  EXPECT_EQ(summary.counters.acked, 2);
  EXPECT_THAT(summary.stopped,
              StatusIs(absl::StatusCode::kDataLoss, HasSubstr("frame source: log truncated")));
}

TEST(FrameDelivererCreate, RefusesBadOptions) {
  auto channel = grpc::CreateChannel("127.0.0.1:1", grpc::InsecureChannelCredentials());
  DeliveryOptions options;
  options.max_attempts = -1;
  EXPECT_THAT(FrameDeliverer::Create(channel, options),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("max_attempts")));
  options.max_attempts = 0;  // no limit
  EXPECT_THAT(FrameDeliverer::Create(channel, options), IsOk());
  options.jitter = 1.5;
  EXPECT_THAT(FrameDeliverer::Create(channel, options),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("jitter")));
  EXPECT_THAT(FrameDeliverer::Create(nullptr, DeliveryOptions()),
              StatusIs(absl::StatusCode::kInvalidArgument));
}

TEST(RetryPolicy, TransientCodesOnly) {
  EXPECT_TRUE(IsRetryableStreamError(absl::UnavailableError("")));
  EXPECT_TRUE(IsRetryableStreamError(absl::DeadlineExceededError("")));
  EXPECT_FALSE(IsRetryableStreamError(absl::UnimplementedError("")));
  EXPECT_FALSE(IsRetryableStreamError(absl::InvalidArgumentError("")));
  EXPECT_TRUE(IsRetryableRefusal(absl::ResourceExhaustedError("")));
  EXPECT_FALSE(IsRetryableRefusal(absl::InvalidArgumentError("")));
  EXPECT_FALSE(IsRetryableRefusal(absl::FailedPreconditionError("")));
}

}  // namespace
}  // namespace locus::bridge
