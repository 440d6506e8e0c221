#ifndef LOCUS_SERVER_INTERNAL_FRAME_STREAM_REACTOR_H_
#define LOCUS_SERVER_INTERNAL_FRAME_STREAM_REACTOR_H_

#include <cstdint>
#include <deque>
#include <map>
#include <string>
#include <utility>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "core/range_frame.h"
#include "grpcpp/grpcpp.h"
#include "locus/v1/frame.pb.h"
#include "server/auth/call_authorizer.h"
#include "server/image_queue.h"
#include "server/internal/work_tracker.h"
#include "server/worker_pool.h"

namespace locus::server::internal {

// One StreamFrames call over raw messages. Frames are parsed and decoded on
// the gRPC thread; good ones are stored by an ingest worker; acks are written one at a time in the
// order the frames arrived. At most `max_in_flight` frames are read but not
// yet acknowledged, so a fast sender is paced by the store instead of
// filling memory.
//
// Frames of one (source_id, frame_id) are stored in the order they were
// read, one after another: a frame whose key is being ingested waits for
// that task, which takes it next, so the first sent is the one stored and
// a later one is the duplicate or the conflict, however many workers run.
//
// A message that does not parse as a locus.v1.Frame ends the stream: no
// more is read, the frames before it are acked, and the call finishes
// INVALID_ARGUMENT naming the message's place in the stream (gRPC's own
// parsing could not tell it from the client half-closing).
//
// Each frame's source_id is checked against `access` (the call's token)
// before anything else: a source it may not write is acked with the
// refusal (PERMISSION_DENIED naming frame.source_id) and not stored.
//
// While it has frames in flight the call holds one unit of `work` (see
// WorkTracker); once draining, new frames are refused with UNAVAILABLE.
//
// Lifetime: gRPC owns the reactor from StreamFrames until OnDone, which
// deletes it. Finish is called only once no read, write or ingest task is
// outstanding, so no worker touches the reactor after it is gone. No gRPC
// operation is started while `mutex_` is held.
class FrameStreamReactor final
    : public grpc::ServerBidiReactor<grpc::ByteBuffer, grpc::ByteBuffer> {
 public:
  FrameStreamReactor(ImageQueue* image_queue, WorkerPool* ingest_pool, WorkTracker* work,
                     int max_in_flight, auth::CallAccess access = {});

  void OnReadDone(bool ok) override;
  void OnWriteDone(bool ok) override;
  void OnCancel() override;
  void OnDone() override;

 private:
  // gRPC operations decided under the lock and started after releasing it.
  struct Actions {
    bool start_read = false;
    bool start_write = false;
    bool finish = false;
    grpc::Status finish_status;
    // Ends the call's unit of work; a copy, as `this` may be gone by then.
    WorkTracker* end_work = nullptr;
  };

  using Key = std::pair<std::string, uint64_t>;  // (source_id, frame_id)
  // A frame read while another of its key was being ingested.
  struct WaitingFrame {
    uint64_t sequence = 0;
    v1::FrameAck ack;
    core::RangeFrame frame;
  };

  ~FrameStreamReactor() override = default;

  // Submits an accepted frame to an ingest worker, or queues it behind the
  // task ingesting its key. False when the pool's queue is full (not stored).
  bool SubmitOrWait(uint64_t sequence, const v1::FrameAck& ack, core::RangeFrame frame);

  // Ends reading at a message that does not parse (on the gRPC thread).
  void RefuseUnparsable();
  // Runs on an ingest worker.
  void Ingest(uint64_t sequence, v1::FrameAck ack, core::RangeFrame frame);
  // Records the ack of frame `sequence`, releasing acks in arrival order.
  void CompleteLocked(uint64_t sequence, v1::FrameAck ack) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_);
  Actions NextActionsLocked() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_);
  // Starts the decided operations; `this` may be deleted once it returns.
  void Perform(Actions actions);

  ImageQueue* const image_queue_;
  WorkerPool* const ingest_pool_;
  WorkTracker* const work_;
  const int max_in_flight_;
  const auth::CallAccess access_;

  // Written by gRPC during a read; touched only between reads.
  grpc::ByteBuffer incoming_;

  absl::Mutex mutex_;
  // The ack being written, serialized; changed only when no write is in flight.
  grpc::ByteBuffer writing_ ABSL_GUARDED_BY(mutex_);
  uint64_t next_sequence_ ABSL_GUARDED_BY(mutex_) = 0;    // of the next frame read
  uint64_t next_to_release_ ABSL_GUARDED_BY(mutex_) = 0;  // next ack to queue for writing
  std::map<uint64_t, v1::FrameAck> completed_ ABSL_GUARDED_BY(mutex_);  // out of order
  std::deque<v1::FrameAck> to_write_ ABSL_GUARDED_BY(mutex_);
  // Keys with an ingest task submitted or running, each with the frames
  // waiting for it in arrival order (counted in ingesting_).
  std::map<Key, std::deque<WaitingFrame>> busy_keys_ ABSL_GUARDED_BY(mutex_);
  int in_flight_ ABSL_GUARDED_BY(mutex_) = 0;  // frames read whose ack is not yet written
  int ingesting_ ABSL_GUARDED_BY(mutex_) = 0;  // ingest tasks submitted, not yet completed
  bool read_in_flight_ ABSL_GUARDED_BY(mutex_) = false;
  bool write_in_flight_ ABSL_GUARDED_BY(mutex_) = false;
  bool reads_done_ ABSL_GUARDED_BY(mutex_) = false;  // client half-closed (or the call broke)
  // A message did not parse: the call's status once every earlier ack is written.
  grpc::Status unparsable_ ABSL_GUARDED_BY(mutex_);
  bool broken_ ABSL_GUARDED_BY(mutex_) = false;  // cancelled, or a write failed
  bool finished_ ABSL_GUARDED_BY(mutex_) = false;
  bool holding_work_ ABSL_GUARDED_BY(mutex_) = false;  // a unit of work_ is counted
};

}  // namespace locus::server::internal

#endif  // LOCUS_SERVER_INTERNAL_FRAME_STREAM_REACTOR_H_
