#ifndef LOCUS_CLIENT_FRAME_UPLOADER_H_
#define LOCUS_CLIENT_FRAME_UPLOADER_H_

// Streams frames to the server over StreamFrames, one frame in flight: each
// frame is written, then its FrameAck is awaited. A frame counts as
// delivered only when its ack says OK (durably stored, or already stored:
// duplicate = true).

#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "client/terrain_map_client.h"
#include "core/range_frame.h"
#include "grpcpp/channel.h"
#include "grpcpp/client_context.h"
#include "grpcpp/support/sync_stream.h"
#include "locus/v1/frame.pb.h"
#include "locus/v1/terrain_map_service.grpc.pb.h"

namespace locus::client {

struct UploaderOptions {
  // Bound on one SendAndWait (write and ack) and on Close. When it passes
  // the stream is cancelled: DEADLINE_EXCEEDED, and the uploader is closed.
  absl::Duration ack_timeout = absl::Seconds(30);
  // The stream waits for the channel to become ready (within ack_timeout)
  // instead of failing at once while the server is unreachable.
  bool wait_for_ready = true;
};

// Not thread-safe: use one uploader from one thread at a time (open
// several for parallel streams).
class FrameUploader {
 public:
  // Opens a StreamFrames call. Never blocks: the call starts with the first
  // frame. INVALID_ARGUMENT for a null channel or a non-positive timeout.
  static absl::StatusOr<std::unique_ptr<FrameUploader>> Open(TerrainMapClient& client,
                                                             UploaderOptions options = {});
  static absl::StatusOr<std::unique_ptr<FrameUploader>> Open(std::shared_ptr<grpc::Channel> channel,
                                                             UploaderOptions options = {});

  FrameUploader(const FrameUploader&) = delete;
  FrameUploader& operator=(const FrameUploader&) = delete;
  // Cancels the stream if it was not closed.
  ~FrameUploader();

  // Sends one frame and waits for its ack. OK: the ack (status OK;
  // duplicate tells whether the key was stored before). Errors:
  //  * the server refused the frame: the ack's status (INVALID_ARGUMENT
  //    naming the field, ...); the frame is not stored, is_open() stays true
  //    and the next frame may follow on the same stream;
  //  * the stream failed: its gRPC status (UNAVAILABLE, CANCELLED, ...) or
  //    DEADLINE_EXCEEDED after ack_timeout, prefixed "StreamFrames: ";
  //    INTERNAL for an ack naming another frame. is_open() is then false and
  //    the frame's fate is unknown: re-send it on a new uploader (the server
  //    is idempotent).
  //  * FAILED_PRECONDITION when the uploader is already closed.
  absl::StatusOr<v1::FrameAck> SendAndWait(const core::RangeFrame& frame);
  absl::StatusOr<v1::FrameAck> SendAndWait(const v1::Frame& frame);

  // True until the stream fails or is closed.
  bool is_open() const { return open_; }

  // Cancels the call; the one thread-safe method: a SendAndWait in progress
  // on another thread returns CANCELLED soon (the frame's fate unknown) and
  // the uploader is closed. For a program that stops while the server is
  // slow or unreachable.
  void Cancel() { context_.TryCancel(); }

  // Half-closes the stream and returns the call's final status (OK for a
  // clean end, or the failure that closed the stream earlier).
  absl::Status Close();

 private:
  FrameUploader(std::shared_ptr<grpc::Channel> channel, UploaderOptions options);

  // Ends the call: drains the acks the server still sends, then Finish().
  // Records and returns the final status; is_open() becomes false.
  absl::Status FinishCall();
  // The watchdog cancels the call when an armed deadline passes.
  void Arm();
  void Disarm();
  bool TimedOut();
  void WatchdogLoop();

  UploaderOptions options_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::TerrainMapService::Stub> stub_;
  grpc::ClientContext context_;
  std::unique_ptr<grpc::ClientReaderWriter<v1::Frame, v1::FrameAck>> stream_;
  bool open_ = true;
  std::optional<absl::Status> final_status_;

  std::mutex mutex_;
  std::condition_variable cv_;
  std::optional<absl::Time> armed_until_;  // guarded by mutex_
  bool timed_out_ = false;                 // guarded by mutex_
  bool stopping_ = false;                  // guarded by mutex_
  std::thread watchdog_;
};

}  // namespace locus::client

#endif  // LOCUS_CLIENT_FRAME_UPLOADER_H_
