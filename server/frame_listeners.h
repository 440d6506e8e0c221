#ifndef LOCUS_SERVER_FRAME_LISTENERS_H_
#define LOCUS_SERVER_FRAME_LISTENERS_H_

#include <cstdint>
#include <functional>
#include <map>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "core/preprocessed_frame.h"

namespace locus::server {

// Who wants to hear of each newly stored frame (WatchElevationMap). The
// Image Queue Manager notifies after a frame is stored and visible to
// Infos and Load. Thread-safe.
class FrameListenerRegistry {
 public:
  // Called on the thread that stored the frame (an ingest worker), once per
  // newly stored frame, never for a duplicate or a refused one. It must be
  // quick (it delays the frame's ack) and must not add or remove listeners.
  using Listener = std::function<void(const core::PreprocessedFrame& frame)>;

  // Keeps a listener registered; destroying or Reset()ing it unregisters
  // the listener and waits for a call in progress, so afterwards the
  // listener is never running and never called again. The registry must
  // outlive it.
  class Handle {
   public:
    Handle() = default;
    Handle(Handle&& other) noexcept;
    Handle& operator=(Handle&& other) noexcept;
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    ~Handle() { Reset(); }

    void Reset();
    bool registered() const { return registry_ != nullptr; }

   private:
    friend class FrameListenerRegistry;
    Handle(FrameListenerRegistry* registry, uint64_t id) : registry_(registry), id_(id) {}

    FrameListenerRegistry* registry_ = nullptr;
    uint64_t id_ = 0;
  };

  FrameListenerRegistry() = default;
  FrameListenerRegistry(const FrameListenerRegistry&) = delete;
  FrameListenerRegistry& operator=(const FrameListenerRegistry&) = delete;

  Handle Add(Listener listener);
  // Calls every listener, in the order they were added.
  void Notify(const core::PreprocessedFrame& frame);
  int size() const;

 private:
  void Remove(uint64_t id);

  // Held while notifying, so that Remove waits for a call in progress.
  mutable absl::Mutex mutex_;
  uint64_t next_id_ ABSL_GUARDED_BY(mutex_) = 1;
  std::map<uint64_t, Listener> listeners_ ABSL_GUARDED_BY(mutex_);
};

}  // namespace locus::server

#endif  // LOCUS_SERVER_FRAME_LISTENERS_H_
