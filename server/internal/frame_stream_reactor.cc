#include "server/internal/frame_stream_reactor.h"

#include <optional>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "proto/conversions.h"
#include "server/internal/raw_messages.h"

namespace locus::server::internal {

FrameStreamReactor::FrameStreamReactor(ImageQueue* image_queue, WorkerPool* ingest_pool,
                                       WorkTracker* work, int max_in_flight,
                                       auth::CallAccess access)
    : image_queue_(image_queue),
      ingest_pool_(ingest_pool),
      work_(work),
      max_in_flight_(max_in_flight > 0 ? max_in_flight : 1),
      access_(std::move(access)) {
  {
    absl::MutexLock lock(&mutex_);
    read_in_flight_ = true;
  }
  StartRead(&incoming_);
}

void FrameStreamReactor::OnReadDone(bool ok) {
  if (!ok) {
    // Half-close by the client, or the call broke.
    Actions actions;
    {
      absl::MutexLock lock(&mutex_);
      read_in_flight_ = false;
      reads_done_ = true;
      actions = NextActionsLocked();
    }
    Perform(std::move(actions));
    return;
  }

  v1::Frame message;
  if (!ParseRawMessage(incoming_, &message)) {
    RefuseUnparsable();
    return;
  }
  incoming_.Clear();  // decoded below into a frame of its own
  image_queue_->stats().CountAcquired();
  v1::FrameAck ack;
  ack.set_source_id(message.source_id());
  ack.set_frame_id(message.frame_id());
  // Before decoding: a caller that may not write the source learns nothing
  // about the rest of its frame.
  absl::Status allowed = access_.CheckSource("frame.source_id", message.source_id());
  absl::StatusOr<core::RangeFrame> frame =
      allowed.ok() ? proto::FrameFromProto(message) : absl::StatusOr<core::RangeFrame>(allowed);

  uint64_t sequence = 0;
  bool accepted = false;  // to be stored: valid, and the server is not draining
  {
    absl::MutexLock lock(&mutex_);
    read_in_flight_ = false;
    sequence = next_sequence_++;
    ++in_flight_;
    if (!holding_work_) holding_work_ = work_->TryBegin();
    accepted = frame.ok() && holding_work_ && !work_->draining();
    if (accepted) ++ingesting_;
  }

  if (!frame.ok()) {
    image_queue_->stats().CountRefused();
    proto::StatusToProto(frame.status(), ack.mutable_status());
  } else if (!accepted) {
    image_queue_->stats().CountRefused();
    proto::StatusToProto(absl::UnavailableError("frame: locus-server is shutting down; the frame "
                                                "was not stored, resend it when it is back"),
                         ack.mutable_status());
  } else if (SubmitOrWait(sequence, ack, *std::move(frame))) {
    // A worker completes it.
  } else {
    accepted = false;
    image_queue_->stats().CountRefused();
    proto::StatusToProto(
        absl::ResourceExhaustedError(absl::StrCat(
            "frame: the server's ingest queue is full (", ingest_pool_->queue_capacity(),
            " frames); the frame was not stored, resend it later")),
        ack.mutable_status());
    absl::MutexLock lock(&mutex_);
    --ingesting_;
  }

  Actions actions;
  {
    absl::MutexLock lock(&mutex_);
    // Without an ingest task the ack is known now; with one, the task adds it.
    if (!accepted) CompleteLocked(sequence, std::move(ack));
    // Reads the next frame at once while fewer than max_in_flight_ are
    // unacknowledged, so storage of this one overlaps the next transfer.
    actions = NextActionsLocked();
  }
  Perform(std::move(actions));
}

void FrameStreamReactor::RefuseUnparsable() {
  Actions actions;
  {
    absl::MutexLock lock(&mutex_);
    read_in_flight_ = false;
    reads_done_ = true;  // nothing after it can be trusted to be a frame either
    unparsable_ = grpc::Status(
        grpc::StatusCode::INVALID_ARGUMENT,
        absl::StrCat("StreamFrames: message ", next_sequence_ + 1, " of the stream (",
                     incoming_.Length(),
                     " bytes) does not parse as a locus.v1.Frame message; the frames before "
                     "it were acknowledged, it and any after it were not read: resend from it"));
    actions = NextActionsLocked();
  }
  Perform(std::move(actions));
}

bool FrameStreamReactor::SubmitOrWait(uint64_t sequence, const v1::FrameAck& ack,
                                      core::RangeFrame frame) {
  Key key(frame.source_id, frame.frame_id);
  {
    absl::MutexLock lock(&mutex_);
    const auto [busy, inserted] = busy_keys_.try_emplace(key);
    if (!inserted) {
      busy->second.push_back({sequence, ack, std::move(frame)});
      return true;
    }
  }
  // `ack = ack`: a copy of its own, not const like a by-copy capture of the
  // const reference, so that the task can move it.
  if (ingest_pool_->TrySubmit([this, sequence, ack = ack, decoded = std::move(frame)]() mutable {
        Ingest(sequence, std::move(ack), std::move(decoded));
      })) {
    return true;
  }
  // Nothing waits behind it: frames are read one at a time, on this thread.
  absl::MutexLock lock(&mutex_);
  busy_keys_.erase(key);
  return false;
}

void FrameStreamReactor::Ingest(uint64_t sequence, v1::FrameAck ack, core::RangeFrame frame) {
  const Key key(frame.source_id, frame.frame_id);
  for (;;) {
    absl::StatusOr<bool> newly_stored = image_queue_->Ingest(std::move(frame));
    if (newly_stored.ok()) {
      proto::StatusToProto(absl::OkStatus(), ack.mutable_status());
      ack.set_duplicate(!*newly_stored);
    } else {
      proto::StatusToProto(newly_stored.status(), ack.mutable_status());
    }
    std::optional<WaitingFrame> next;  // a frame of the key waits: this task stores it next
    Actions actions;
    {
      absl::MutexLock lock(&mutex_);
      --ingesting_;
      CompleteLocked(sequence, std::move(ack));
      const auto busy = busy_keys_.find(key);
      if (busy->second.empty()) {
        busy_keys_.erase(busy);
      } else {
        next = std::move(busy->second.front());
        busy->second.pop_front();
      }
      actions = NextActionsLocked();
    }
    // With a frame left, ingesting_ > 0 keeps the call (and `this`) alive.
    Perform(std::move(actions));
    if (!next.has_value()) return;
    sequence = next->sequence;
    ack = std::move(next->ack);
    frame = std::move(next->frame);
  }
}

void FrameStreamReactor::OnWriteDone(bool ok) {
  Actions actions;
  {
    absl::MutexLock lock(&mutex_);
    write_in_flight_ = false;
    if (ok) {
      --in_flight_;
    } else {
      broken_ = true;  // the client is gone; the remaining acks have nowhere to go
    }
    actions = NextActionsLocked();
  }
  Perform(std::move(actions));
}

void FrameStreamReactor::OnCancel() {
  Actions actions;
  {
    absl::MutexLock lock(&mutex_);
    broken_ = true;
    actions = NextActionsLocked();
  }
  Perform(std::move(actions));
}

void FrameStreamReactor::OnDone() {
  bool holding = false;
  {
    absl::MutexLock lock(&mutex_);
    holding = holding_work_;
  }
  if (holding) work_->End();
  delete this;
}

void FrameStreamReactor::CompleteLocked(uint64_t sequence, v1::FrameAck ack) {
  completed_.emplace(sequence, std::move(ack));
  for (auto it = completed_.begin(); it != completed_.end() && it->first == next_to_release_;
       it = completed_.erase(it)) {
    to_write_.push_back(std::move(it->second));
    ++next_to_release_;
  }
}

FrameStreamReactor::Actions FrameStreamReactor::NextActionsLocked() {
  Actions actions;
  if (finished_) return actions;
  if (!broken_ && !write_in_flight_ && !to_write_.empty()) {
    if (SerializeRawMessage(to_write_.front(), &writing_)) {
      write_in_flight_ = true;
      actions.start_write = true;
    } else {
      broken_ = true;  // cannot happen to an ack of a few bytes; ends the call, never hangs it
    }
    to_write_.pop_front();
  }
  if (!broken_ && !reads_done_ && !read_in_flight_ && in_flight_ < max_in_flight_) {
    read_in_flight_ = true;
    actions.start_read = true;
  }
  const bool idle = !read_in_flight_ && !write_in_flight_ && ingesting_ == 0;
  if (idle && broken_) {
    finished_ = true;
    actions.finish = true;
    actions.finish_status = grpc::Status(grpc::StatusCode::CANCELLED, "StreamFrames cancelled");
  } else if (idle && reads_done_ && in_flight_ == 0) {
    finished_ = true;
    actions.finish = true;
    actions.finish_status = unparsable_;  // OK unless a message did not parse
  }
  // Every frame delivered and the stream merely open: nothing to wait for at
  // shutdown. (A finishing call keeps its unit until OnDone.)
  if (!actions.finish && holding_work_ && in_flight_ == 0 && ingesting_ == 0) {
    holding_work_ = false;
    actions.end_work = work_;
  }
  return actions;
}

void FrameStreamReactor::Perform(Actions actions) {
  // No other thread can finish the call while this one holds a decided read
  // or write (the flags were set under the lock), so `this` stays valid
  // until the last call below. end_work is a copy: it needs no `this`.
  if (actions.end_work != nullptr) actions.end_work->End();
  if (actions.start_read) StartRead(&incoming_);
  if (actions.start_write) StartWrite(&writing_);
  if (actions.finish) Finish(std::move(actions.finish_status));
}

}  // namespace locus::server::internal
