#ifndef LOCUS_SENSOR_BRIDGE_BRIDGE_FRAME_DELIVERY_H_
#define LOCUS_SENSOR_BRIDGE_BRIDGE_FRAME_DELIVERY_H_

// Delivery of frames to the server with retries: one frame in flight over
// a FrameUploader; when the stream fails, a new one is opened after a
// backoff and the unacked frame is sent again (the server is idempotent: a
// frame that was stored before the failure is acked duplicate = true). A
// frame counts as delivered only when it is acked OK.

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <random>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/notification.h"
#include "absl/time/time.h"
#include "client/frame_uploader.h"
#include "core/range_frame.h"
#include "grpcpp/channel.h"
#include "locus/v1/frame.pb.h"

namespace locus::bridge {

// A try that failed and is about to be made again.
struct RetryNotice {
  std::string source_id;
  uint64_t frame_id = 0;
  int next_attempt = 0;  // 2 for the first retry
  absl::Duration wait;   // before it
  absl::Status cause;    // why the last try failed (the refusal or the stream's end)
};

struct DeliveryOptions {
  // Tries per frame, the first included, for stream failures and transient
  // refusals. >= 1; 0: no limit (until Cancel()).
  int max_attempts = 5;
  // Wait before the n-th retry: initial_backoff * 2^(n-1), at most
  // max_backoff, times a random factor in [1 - jitter, 1 + jitter] (jitter in
  // [0, 1]) so that robots that lost the same server do not all come back at
  // the same instant.
  absl::Duration initial_backoff = absl::Milliseconds(250);
  absl::Duration max_backoff = absl::Seconds(4);
  double jitter = 0.0;
  // Called before each retry (may be empty): the cause reaches the operator
  // while the bridge waits for the server or its store to recover.
  std::function<void(const RetryNotice&)> on_retry;
  // Called on the delivering thread after the first ack on each new stream
  // (1 for the first), before Deliver returns (may be empty): the server is
  // back, and may hold newer state for the source (its calibration).
  std::function<void(int64_t streams_opened)> on_stream_answered;
  client::UploaderOptions uploader;
};

// Codes worth another try. A stream that ended with one of these is
// reopened: UNAVAILABLE, DEADLINE_EXCEEDED, ABORTED, CANCELLED,
// RESOURCE_EXHAUSTED, INTERNAL, UNKNOWN.
bool IsRetryableStreamError(const absl::Status& status);
// An ack refusing a frame with one of these is retried on the same stream
// (the server pushes back or its store is briefly unavailable):
// UNAVAILABLE, RESOURCE_EXHAUSTED, ABORTED, DEADLINE_EXCEEDED. Any other
// refusal (INVALID_ARGUMENT naming the field, ...) is final.
bool IsRetryableRefusal(const absl::Status& status);

// Not thread-safe, but for Cancel().
class FrameDeliverer {
 public:
  // INVALID_ARGUMENT for a null channel or bad options.
  static absl::StatusOr<std::unique_ptr<FrameDeliverer>> Create(
      std::shared_ptr<grpc::Channel> channel, const DeliveryOptions& options = {});

  // OK: the frame's OK ack (duplicate tells whether it was stored before).
  // Otherwise the final refusal (the ack's status) or the last stream
  // error once max_attempts are spent or the error is not retryable.
  absl::StatusOr<v1::FrameAck> Deliver(const core::RangeFrame& frame);
  absl::StatusOr<v1::FrameAck> Deliver(const v1::Frame& frame);

  // Closes the current stream, if any, and returns its final status.
  absl::Status Close();

  // Thread-safe: a Deliver in progress stops soon (its wait cut short, its
  // stream cancelled) and returns CANCELLED, as does every later one.
  void Cancel();

  int64_t retries() const { return retries_; }  // every extra try
  int64_t streams_opened() const { return streams_opened_; }
  // Tries spent on the last Deliver (1 when it went through at once).
  int last_attempts() const { return last_attempts_; }
  // The last Deliver failed because the server refused the frame for good
  // (its ack said so, with a code that is not push-back); the stream is
  // still usable. False after a stream failure, and after push-back that
  // outlasted max_attempts (the store cannot write, the queue stays full):
  // the next frame would fare no better.
  bool last_refused() const { return last_refused_; }

 private:
  FrameDeliverer(std::shared_ptr<grpc::Channel> channel, DeliveryOptions options);
  absl::Duration Backoff(int retry);
  absl::StatusOr<v1::FrameAck> Cancelled(const v1::Frame& frame) const;

  std::shared_ptr<grpc::Channel> channel_;
  DeliveryOptions options_;
  std::mt19937_64 random_;
  absl::Notification cancelled_;
  std::mutex uploader_mutex_;  // guards the pointer for Cancel(), not the stream
  std::unique_ptr<client::FrameUploader> uploader_;
  int64_t retries_ = 0;
  int64_t streams_opened_ = 0;
  int64_t streams_answered_ = 0;  // told to on_stream_answered
  int last_attempts_ = 0;
  bool last_refused_ = false;
};

// What happened to one frame.
struct FrameOutcome {
  std::string source_id;
  uint64_t frame_id = 0;
  absl::StatusOr<v1::FrameAck> result;
  int attempts = 0;
};

}  // namespace locus::bridge

#endif  // LOCUS_SENSOR_BRIDGE_BRIDGE_FRAME_DELIVERY_H_
