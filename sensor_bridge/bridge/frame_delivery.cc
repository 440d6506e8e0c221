#include "sensor_bridge/bridge/frame_delivery.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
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
    std::shared_ptr<grpc::Channel> channel, DeliveryOptions options) {
  if (channel == nullptr) return absl::InvalidArgumentError("channel: null");
  if (options.max_attempts < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_attempts: must be >= 1, got ", options.max_attempts));
  }
  if (options.initial_backoff < absl::ZeroDuration() ||
      options.max_backoff < options.initial_backoff) {
    return absl::InvalidArgumentError("backoff: need 0 <= initial_backoff <= max_backoff");
  }
  if (options.uploader.ack_timeout <= absl::ZeroDuration()) {
    return absl::InvalidArgumentError("ack_timeout: must be > 0");
  }
  if (!(options.frames_per_s >= 0.0) || !std::isfinite(options.frames_per_s)) {
    return absl::InvalidArgumentError(
        absl::StrCat("frames_per_s: must be finite and >= 0 (0: no limit), got ",
                     options.frames_per_s));
  }
  return std::unique_ptr<FrameDeliverer>(new FrameDeliverer(std::move(channel), options));
}

FrameDeliverer::FrameDeliverer(std::shared_ptr<grpc::Channel> channel, DeliveryOptions options)
    : channel_(std::move(channel)), options_(options) {}

absl::Duration FrameDeliverer::Backoff(int retry) const {
  absl::Duration wait = options_.initial_backoff;
  for (int i = 1; i < retry && wait < options_.max_backoff; ++i) wait *= 2;
  return std::min(wait, options_.max_backoff);
}

absl::StatusOr<v1::FrameAck> FrameDeliverer::Deliver(const core::RangeFrame& frame) {
  v1::Frame wire;
  proto::FrameToProto(frame, &wire);
  return Deliver(wire);
}

absl::StatusOr<v1::FrameAck> FrameDeliverer::Deliver(const v1::Frame& frame) {
  absl::Status last;
  last_refused_ = false;
  for (int attempt = 1; attempt <= options_.max_attempts; ++attempt) {
    last_attempts_ = attempt;
    if (attempt > 1) {
      ++retries_;
      const absl::Duration wait = Backoff(attempt - 1);
      if (options_.on_retry) {
        options_.on_retry({frame.source_id(), frame.frame_id(), attempt, wait, last});
      }
      absl::SleepFor(wait);
    }
    if (uploader_ == nullptr || !uploader_->is_open()) {
      absl::StatusOr<std::unique_ptr<client::FrameUploader>> uploader =
          client::FrameUploader::Open(channel_, options_.uploader);
      if (!uploader.ok()) return uploader.status();
      uploader_ = *std::move(uploader);
      ++streams_opened_;
    }
    absl::StatusOr<v1::FrameAck> ack = uploader_->SendAndWait(frame);
    if (ack.ok()) return ack;
    last = ack.status();
    if (uploader_->is_open()) {
      // The server answered: a refusal. Final unless it is push-back.
      if (!IsRetryableRefusal(last)) {
        last_refused_ = true;
        return last;
      }
    } else {
      uploader_.reset();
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
  uploader_.reset();
  return status;
}

DeliverySummary DeliverAll(FrameSource& source, FrameDeliverer& deliverer,
                           const std::function<void(const FrameOutcome&)>& on_frame) {
  DeliverySummary summary;
  const int64_t retries_before = deliverer.retries();
  const absl::Time start = absl::Now();
  while (true) {
    absl::StatusOr<std::optional<v1::Frame>> next = source.NextToSend();
    if (!next.ok()) {
      summary.stopped = absl::Status(next.status().code(),
                                     absl::StrCat("frame source: ", next.status().message()));
      break;
    }
    if (!next->has_value()) break;
    const v1::Frame& frame = **next;
    if (const double rate = deliverer.frames_per_s(); rate > 0.0) {
      absl::SleepFor(start + absl::Seconds(summary.frames / rate) - absl::Now());
    }
    ++summary.frames;
    FrameOutcome outcome;
    outcome.source_id = frame.source_id();
    outcome.frame_id = frame.frame_id();
    outcome.result = deliverer.Deliver(frame);
    outcome.attempts = deliverer.last_attempts();
    if (outcome.result.ok()) {
      ++summary.acked;
      if (outcome.result->duplicate()) ++summary.duplicates;
    }
    // A final refusal concerns this frame alone; anything else (a stream
    // that cannot be restored, push-back that outlasted the retries) stops
    // the run: no later frame would fare better.
    const bool refused = !outcome.result.ok() && deliverer.last_refused();
    if (refused) ++summary.refused;
    if (on_frame) on_frame(outcome);
    if (!outcome.result.ok() && !refused) {
      summary.stopped = outcome.result.status();
      break;
    }
  }
  summary.retries = deliverer.retries() - retries_before;
  return summary;
}

}  // namespace locus::bridge
