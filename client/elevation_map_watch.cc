#include "client/elevation_map_watch.h"

#include <future>
#include <optional>
#include <utility>

#include "absl/base/thread_annotations.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "client/status_conversion.h"
#include "grpcpp/client_context.h"
#include "grpcpp/support/client_callback.h"
#include "proto/watch_metadata.h"

namespace locus::client {

// Shared by the watch and its reactor. The watch always lets go last (it
// waits for the reactor to be gone), so the context, which holds the
// channel, dies on the watch's thread.
struct ElevationMapWatch::State {
  grpc::ClientContext context;
  v1::MapRequest request;

  absl::Mutex mutex;
  bool subscribed ABSL_GUARDED_BY(mutex) = false;
  std::optional<v1::ElevationMap> ready ABSL_GUARDED_BY(mutex);  // received, not yet taken
  bool read_in_flight ABSL_GUARDED_BY(mutex) = false;
  // The hold keeps the call open between reads (the next read is started
  // by Next, outside any reaction); released once no read will follow.
  bool hold_released ABSL_GUARDED_BY(mutex) = false;
  bool cancelled ABSL_GUARDED_BY(mutex) = false;
  bool done ABSL_GUARDED_BY(mutex) = false;
  grpc::Status status ABSL_GUARDED_BY(mutex);
};

class ElevationMapWatch::Reactor final : public grpc::ClientReadReactor<v1::ElevationMap> {
 public:
  explicit Reactor(std::shared_ptr<State> state) : state_(std::move(state)) {}

  std::future<void> Finished() { return finished_.get_future(); }

  void Start(v1::TerrainMapService::Stub& stub) {
    stub.async()->WatchElevationMap(&state_->context, &state_->request, this);
    AddHold();
    {
      absl::MutexLock lock(&state_->mutex);
      state_->read_in_flight = true;
    }
    StartRead(&incoming_);
    StartCall();
  }

  // Called by the watch with the hold still held and no read in flight.
  void ReadNext() { StartRead(&incoming_); }
  void ReleaseHold() { RemoveHold(); }

  void OnReadInitialMetadataDone(bool ok) override {
    // A refused call may end with empty initial metadata: only the server's
    // mark says the watch is live. Otherwise OnDone tells why it ended.
    const bool accepted = ok && state_->context.GetServerInitialMetadata().count(
                                    proto::kWatchAcceptedMetadataKey) > 0;
    absl::MutexLock lock(&state_->mutex);
    if (accepted) state_->subscribed = true;
  }

  void OnReadDone(bool ok) override {
    bool release_hold = false;
    {
      absl::MutexLock lock(&state_->mutex);
      state_->read_in_flight = false;
      if (ok && !state_->cancelled) {
        state_->ready = std::move(incoming_);
        incoming_.Clear();
      } else if (!state_->hold_released) {
        // The stream is over, or Cancel came while this read was in flight
        // (and the read may still have brought a map, which nobody will
        // take): nothing more to read, let the call finish.
        state_->hold_released = true;
        release_hold = true;
      }
    }
    if (release_hold) RemoveHold();
  }

  void OnDone(const grpc::Status& status) override {
    {
      absl::MutexLock lock(&state_->mutex);
      state_->status = status;
      state_->done = true;
    }
    // Our reference to the state goes with us; the watch keeps its own until
    // `finished` is set. Dropping the last one here, on gRPC's callback
    // thread, could destroy the channel where gRPC cannot join its own
    // thread (grpc/grpc#32584).
    std::promise<void> finished = std::move(finished_);
    delete this;
    finished.set_value();
  }

 private:
  std::shared_ptr<State> state_;
  v1::ElevationMap incoming_;
  std::promise<void> finished_;
};

std::unique_ptr<ElevationMapWatch> ElevationMapWatch::Start(v1::TerrainMapService::Stub& stub,
                                                            const v1::MapRequest& request) {
  auto state = std::make_shared<State>();
  state->request = request;
  auto* reactor = new Reactor(state);
  std::unique_ptr<ElevationMapWatch> watch(
      new ElevationMapWatch(state, reactor, reactor->Finished()));
  reactor->Start(stub);
  return watch;
}

ElevationMapWatch::~ElevationMapWatch() {
  Cancel();
  reactor_finished_.wait();
}

void ElevationMapWatch::Cancel() {
  state_->context.TryCancel();
  bool release_hold = false;
  {
    absl::MutexLock lock(&state_->mutex);
    state_->cancelled = true;
    state_->ready.reset();
    // A read in flight releases the hold itself when it ends.
    if (!state_->read_in_flight && !state_->hold_released) {
      state_->hold_released = true;
      release_hold = true;
    }
  }
  // The hold was still ours, so the reactor is alive.
  if (release_hold) reactor_->ReleaseHold();
}

absl::Status ElevationMapWatch::WaitUntilSubscribed(absl::Duration timeout) {
  absl::MutexLock lock(&state_->mutex);
  const auto subscribed_or_done = [this]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(state_->mutex) {
    return state_->subscribed || state_->done;
  };
  if (!state_->mutex.AwaitWithTimeout(absl::Condition(&subscribed_or_done), timeout)) {
    return absl::DeadlineExceededError(
        absl::StrCat("WatchElevationMap: not accepted within ", absl::FormatDuration(timeout)));
  }
  if (state_->done && !state_->status.ok()) {
    return FromGrpcStatus(state_->status, "WatchElevationMap");
  }
  return absl::OkStatus();
}

absl::StatusOr<ElevationMapReply> ElevationMapWatch::Next(absl::Duration timeout) {
  std::optional<v1::ElevationMap> map;
  bool read_next = false;
  {
    absl::MutexLock lock(&state_->mutex);
    const auto ready_or_done = [this]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(state_->mutex) {
      return state_->ready.has_value() || state_->done;
    };
    if (!state_->mutex.AwaitWithTimeout(absl::Condition(&ready_or_done), timeout)) {
      return absl::DeadlineExceededError(
          absl::StrCat("WatchElevationMap: no new map within ", absl::FormatDuration(timeout)));
    }
    if (state_->ready.has_value()) {
      map = std::move(state_->ready);
      state_->ready.reset();
      // Read on while the call is open; the hold keeps the reactor alive.
      if (!state_->hold_released && !state_->read_in_flight) {
        state_->read_in_flight = true;
        read_next = true;
      }
    } else if (state_->status.ok()) {
      return absl::OutOfRangeError("WatchElevationMap: the server ended the watch");
    } else {
      return FromGrpcStatus(state_->status, "WatchElevationMap");
    }
  }
  if (read_next) reactor_->ReadNext();
  return ElevationMapReplyFromProto(*map, "WatchElevationMap");
}

}  // namespace locus::client
