#include "client/frame_uploader.h"

#include <chrono>
#include <utility>

#include "absl/strings/str_cat.h"
#include "client/status_conversion.h"
#include "proto/conversions.h"

namespace locus::client {

absl::StatusOr<std::unique_ptr<FrameUploader>> FrameUploader::Open(TerrainMapClient& client,
                                                                   UploaderOptions options) {
  return Open(client.channel(), options);
}

absl::StatusOr<std::unique_ptr<FrameUploader>> FrameUploader::Open(
    std::shared_ptr<grpc::Channel> channel, UploaderOptions options) {
  if (channel == nullptr) return absl::InvalidArgumentError("channel: null");
  if (options.ack_timeout <= absl::ZeroDuration()) {
    return absl::InvalidArgumentError("ack_timeout: must be > 0");
  }
  return std::unique_ptr<FrameUploader>(new FrameUploader(std::move(channel), options));
}

FrameUploader::FrameUploader(std::shared_ptr<grpc::Channel> channel, UploaderOptions options)
    : options_(options),
      channel_(std::move(channel)),
      stub_(v1::TerrainMapService::NewStub(channel_)) {
  context_.set_wait_for_ready(options_.wait_for_ready);
  // Send the initial metadata with the first frame, so that creating the
  // stream never blocks on an unreachable server.
  context_.set_initial_metadata_corked(true);
  stream_ = stub_->StreamFrames(&context_);
  watchdog_ = std::thread([this] { WatchdogLoop(); });
}

FrameUploader::~FrameUploader() {
  if (open_) {
    context_.TryCancel();
    FinishCall().IgnoreError();
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  cv_.notify_all();
  watchdog_.join();
}

absl::StatusOr<v1::FrameAck> FrameUploader::SendAndWait(const core::RangeFrame& frame) {
  v1::Frame wire;
  proto::FrameToProto(frame, &wire);
  return SendAndWait(wire);
}

absl::StatusOr<v1::FrameAck> FrameUploader::SendAndWait(const v1::Frame& frame) {
  if (!open_) {
    return absl::FailedPreconditionError(
        absl::StrCat("StreamFrames: the uploader is closed",
                     final_status_.has_value() && !final_status_->ok()
                         ? absl::StrCat(" (", final_status_->ToString(), ")")
                         : ""));
  }
  Arm();
  v1::FrameAck ack;
  const bool written = stream_->Write(frame);
  const bool read = written && stream_->Read(&ack);
  Disarm();
  if (!read) {
    absl::Status status = FinishCall();
    if (status.ok()) {
      // The server ended the call cleanly without acking the frame.
      status = absl::UnavailableError("the server closed the stream before acking the frame");
      final_status_ = status;
    }
    return absl::Status(status.code(),
                        absl::StrCat("StreamFrames: frame ", frame.source_id(), "/",
                                     frame.frame_id(), " not acked: ", status.message()));
  }
  if (ack.source_id() != frame.source_id() || ack.frame_id() != frame.frame_id()) {
    context_.TryCancel();
    FinishCall().IgnoreError();
    final_status_ = absl::InternalError(absl::StrCat("StreamFrames: sent frame ", frame.source_id(),
                                                     "/", frame.frame_id(), ", got an ack for ",
                                                     ack.source_id(), "/", ack.frame_id()));
    return *final_status_;
  }
  absl::Status refused = proto::StatusFromProto(ack.status());
  if (!refused.ok()) return refused;
  return ack;
}

absl::Status FrameUploader::Close() {
  if (!open_) return final_status_.value_or(absl::OkStatus());
  Arm();
  stream_->WritesDone();
  absl::Status status = FinishCall();
  Disarm();
  return status;
}

absl::Status FrameUploader::FinishCall() {
  if (final_status_.has_value()) {
    open_ = false;
    return *final_status_;
  }
  v1::FrameAck unexpected;
  while (stream_->Read(&unexpected)) {
  }
  const grpc::Status grpc_status = stream_->Finish();
  absl::Status status = FromGrpcStatus(grpc_status);
  if (TimedOut()) {
    status = absl::DeadlineExceededError(
        absl::StrCat("no answer within ", absl::FormatDuration(options_.ack_timeout)));
  }
  open_ = false;
  final_status_ = status;
  return status;
}

void FrameUploader::Arm() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    armed_until_ = absl::Now() + options_.ack_timeout;
  }
  cv_.notify_all();
}

void FrameUploader::Disarm() {
  std::lock_guard<std::mutex> lock(mutex_);
  armed_until_.reset();
}

bool FrameUploader::TimedOut() {
  std::lock_guard<std::mutex> lock(mutex_);
  return timed_out_;
}

void FrameUploader::WatchdogLoop() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stopping_) {
    if (!armed_until_.has_value()) {
      cv_.wait(lock);
      continue;
    }
    const absl::Time until = *armed_until_;
    if (absl::Now() >= until) {
      timed_out_ = true;
      armed_until_.reset();
      context_.TryCancel();
      continue;
    }
    cv_.wait_until(lock, absl::ToChronoTime(until));
  }
}

}  // namespace locus::client
