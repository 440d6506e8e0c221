#include "sensor_bridge/bridge/frame_delivery.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"
#include "proto/conversions.h"

namespace locus::bridge {

bool IsRetryableStreamError(const absl::Status& status) {
  switch (status.code()) {
    case absl::StatusCode::kUnavailable:
    case absl::StatusCode::kDeadlineExceeded:
    case absl::StatusCode::kAborted:
    case absl::StatusCode::kCancelled:
    case absl::StatusCode::kResourceExhausted:
    case absl::StatusCode::kInternal:
    case absl::StatusCode::kUnknown:
      return true;
    default:
      return false;
  }
}

bool IsRetryableRefusal(const absl::Status& status) {
  switch (status.code()) {
    case absl::StatusCode::kUnavailable:
    case absl::StatusCode::kResourceExhausted:
    case absl::StatusCode::kAborted:
    case absl::StatusCode::kDeadlineExceeded:
      return true;
    default:
      return false;
  }
}

absl::StatusOr<std::unique_ptr<FrameDeliverer>> FrameDeliverer::Create(
    std::shared_ptr<grpc::Channel> channel, const DeliveryOptions& options) {
  if (channel == nullptr) return absl::InvalidArgumentError("channel: null");
  if (options.max_attempts < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_attempts: must be >= 0 (0: no limit), got ", options.max_attempts));
  }
  if (!(options.jitter >= 0.0 && options.jitter <= 1.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("jitter: must be in [0, 1], got ", options.jitter));
  }
  if (options.initial_backoff < absl::ZeroDuration() ||
      options.max_backoff < options.initial_backoff) {
    return absl::InvalidArgumentError("backoff: need 0 <= initial_backoff <= max_backoff");
  }
  if (options.uploader.ack_timeout <= absl::ZeroDuration()) {
    return absl::InvalidArgumentError("ack_timeout: must be > 0");
  }
  return std::unique_ptr<FrameDeliverer>(new FrameDeliverer(std::move(channel), options));
}

FrameDeliverer::FrameDeliverer(std::shared_ptr<grpc::Channel> channel, DeliveryOptions options)
    : channel_(std::move(channel)), options_(std::move(options)), random_(std::random_device{}()) {}

absl::Duration FrameDeliverer::Backoff(int retry) {
  absl::Duration wait = options_.initial_backoff;
  for (int i = 1; i < retry && wait < options_.max_backoff; ++i) wait *= 2;
  wait = std::min(wait, options_.max_backoff);
  if (options_.jitter > 0.0) {
    wait *= std::uniform_real_distribution<double>(1.0 - options_.jitter,
                                                   1.0 + options_.jitter)(random_);
  }
  return wait;
}

void FrameDeliverer::Cancel() {
  std::lock_guard<std::mutex> lock(uploader_mutex_);
  if (!cancelled_.HasBeenNotified()) cancelled_.Notify();
  if (uploader_ != nullptr) uploader_->Cancel();
}

absl::StatusOr<v1::FrameAck> FrameDeliverer::Cancelled(const v1::Frame& frame) const {
  return absl::CancelledError(
      absl::StrCat("frame ", frame.source_id(), "/", frame.frame_id(), ": delivery cancelled"));
}

absl::StatusOr<v1::FrameAck> FrameDeliverer::Deliver(const core::RangeFrame& frame) {
  v1::Frame wire;
  proto::FrameToProto(frame, &wire);
  return Deliver(wire);
}

absl::StatusOr<v1::FrameAck> FrameDeliverer::Deliver(const v1::Frame& frame) {
  absl::Status last;
  last_refused_ = false;
  last_attempts_ = 0;
  for (int attempt = 1; options_.max_attempts == 0 || attempt <= options_.max_attempts; ++attempt) {
    if (cancelled_.HasBeenNotified()) return Cancelled(frame);
    last_attempts_ = attempt;
    if (attempt > 1) {
      ++retries_;
      const absl::Duration wait = Backoff(attempt - 1);
      if (options_.on_retry) {
        options_.on_retry({frame.source_id(), frame.frame_id(), attempt, wait, last});
      }
      if (cancelled_.WaitForNotificationWithTimeout(wait)) return Cancelled(frame);
    }
    if (uploader_ == nullptr || !uploader_->is_open()) {
      absl::StatusOr<std::unique_ptr<client::FrameUploader>> uploader =
          client::FrameUploader::Open(channel_, options_.uploader);
      if (!uploader.ok()) return uploader.status();
      std::lock_guard<std::mutex> lock(uploader_mutex_);
      uploader_ = *std::move(uploader);
      ++streams_opened_;
      // A Cancel() between the check above and here must not be missed.
      if (cancelled_.HasBeenNotified()) uploader_->Cancel();
    }
    absl::StatusOr<v1::FrameAck> ack = uploader_->SendAndWait(frame);
    if (ack.ok() && streams_opened_ > streams_answered_) {
      streams_answered_ = streams_opened_;
      if (options_.on_stream_answered) options_.on_stream_answered(streams_opened_);
    }
    if (ack.ok()) return ack;
    if (cancelled_.HasBeenNotified()) return Cancelled(frame);
    last = ack.status();
    if (uploader_->is_open()) {
      // The server answered: a refusal. Final unless it is push-back.
      if (!IsRetryableRefusal(last)) {
        last_refused_ = true;
        return last;
      }
    } else {
      {
        std::lock_guard<std::mutex> lock(uploader_mutex_);
        uploader_.reset();
      }
      if (!IsRetryableStreamError(last)) return last;
    }
  }
  return absl::Status(last.code(), absl::StrCat("frame ", frame.source_id(), "/", frame.frame_id(),
                                                " not delivered after ", options_.max_attempts,
                                                " attempts: ", last.message()));
}

absl::Status FrameDeliverer::Close() {
  if (uploader_ == nullptr) return absl::OkStatus();
  absl::Status status = uploader_->Close();
  std::lock_guard<std::mutex> lock(uploader_mutex_);
  uploader_.reset();
  return status;
}

}  // namespace locus::bridge
