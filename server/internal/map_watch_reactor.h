#ifndef LOCUS_SERVER_INTERNAL_MAP_WATCH_REACTOR_H_
#define LOCUS_SERVER_INTERNAL_MAP_WATCH_REACTOR_H_

#include <cstdint>
#include <functional>
#include <set>
#include <utility>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "core/locus_solver.h"
#include "core/preprocessed_frame.h"
#include "grpcpp/grpcpp.h"
#include "locus/v1/elevation_map.pb.h"
#include "proto/conversions.h"
#include "server/frame_listeners.h"
#include "server/image_queue.h"
#include "server/internal/map_job.h"
#include "server/internal/task_timer.h"
#include "server/internal/work_tracker.h"
#include "server/map_budget.h"
#include "server/worker_pool.h"

namespace locus::server::internal {

class MapWatchReactor;

// What the watches have done since start-up, and how many are open.
struct MapWatchCounters {
  int open = 0;
  uint64_t frames_triggering = 0;  // stored frames that made a watch rebuild
  uint64_t frames_ignored = 0;     // stored frames a watch found out of its region
  uint64_t maps_sent = 0;
  uint64_t pool_full_retries = 0;  // builds put off because the map queue was full
};

// The open WatchElevationMap calls: the cap on their number, and the drain
// at shutdown. Thread-safe.
class MapWatchRegistry {
 public:
  explicit MapWatchRegistry(int max_watches) : max_watches_(max_watches) {}

  // OK and registered; RESOURCE_EXHAUSTED at the cap; UNAVAILABLE once
  // draining.
  absl::Status TryAdd(MapWatchReactor* watch);
  void Remove(MapWatchReactor* watch);
  // Every open watch, and any that registers later, finishes with
  // UNAVAILABLE once its map in progress (if any) is done.
  void DrainAll();

  void CountFrame(bool triggering);
  void CountMapSent();
  void CountPoolFullRetry();
  MapWatchCounters counters() const;

 private:
  const int max_watches_;
  mutable absl::Mutex mutex_;
  std::set<MapWatchReactor*> watches_ ABSL_GUARDED_BY(mutex_);
  bool draining_ ABSL_GUARDED_BY(mutex_) = false;
  // A leaf lock: watches count while holding their own.
  mutable absl::Mutex counters_mutex_;
  MapWatchCounters counters_ ABSL_GUARDED_BY(counters_mutex_);
};

struct MapWatchOptions {
  // Least time from the start of one map's build to the start of the next.
  absl::Duration min_interval = absl::Milliseconds(200);
  // Wait before trying again when the map pool's queue is full.
  absl::Duration retry_when_pool_full = absl::Milliseconds(50);
  core::LocusSolverOptions solver;
  MapBudget map_budget;
  // The elevation corrections in force, asked at each map; unset: none.
  std::function<ElevationCorrections()> corrections;
};

// One WatchElevationMap call. It listens to the Image Queue Manager; a
// stored frame that the map would use (MapWouldUseFrame: the same subimage
// query that picks a map's frames) marks the watch dirty. A dirty watch builds a map on the map
// pool when no map is being built or written and min_interval has passed since the last build
// started (a TaskTimer wakes it otherwise), clearing dirty as the build
// takes its snapshot: frames stored meanwhile coalesce into the next build,
// newest frames first (latest wins), and the server never holds more than
// one map per watch. A full map queue is retried later, not an error.
//
// The first map is built at once when a frame of the source is stored;
// otherwise the watch waits for the first frame that may see the region.
// Initial metadata (proto::kWatchAcceptedMetadataKey) is sent at once, so
// a client can tell that the subscription is live before any map. BODY_CURRENT is resolved per map
// (the body pose of the newest frame then).
//
// The call ends: CANCELLED when the client cancels; UNAVAILABLE when the
// server drains; a solver error (e.g. too many cells) as its status. It
// holds one unit of `work` until done, so shutdown waits for it (briefly:
// a draining watch finishes as soon as its map in progress is done).
//
// Lifetime: gRPC owns the reactor until OnDone, which deletes it. Finish is
// called only once no build, write, timer or listener call is outstanding;
// no gRPC operation is started while `mutex_` is held.
class MapWatchReactor final : public grpc::ServerWriteReactor<grpc::ByteBuffer> {
 public:
  // gRPC operations decided under the lock and started after releasing it.
  struct Actions {
    bool start_write = false;
    bool finish = false;
    grpc::Status finish_status;
    bool any() const { return start_write || finish; }
  };

  // `work` already counts this call (TryBegin); OnDone ends it.
  MapWatchReactor(grpc::CallbackServerContext* context, proto::ParsedMapRequest request,
                  ImageQueue* image_queue, WorkerPool* map_pool, TaskTimer* timer,
                  MapWatchRegistry* registry, WorkTracker* work, MapWatchOptions options);

  void OnSendInitialMetadataDone(bool ok) override;
  void OnWriteDone(bool ok) override;
  void OnCancel() override;
  void OnDone() override;

  // For MapWatchRegistry::DrainAll, under the registry's lock: decides what
  // the drain starts. The registry then calls Perform (outside its lock)
  // when actions.any().
  Actions StartDraining();
  // Starts the decided operations; `this` may be deleted once it returns.
  void Perform(Actions actions);

 private:
  ~MapWatchReactor() override = default;

  // The FrameListener: runs on an ingest worker.
  void OnFrameStored(const core::PreprocessedFrame& frame);
  // Runs on a map worker.
  void Build();
  // Runs on the timer thread.
  void OnTimer();
  // Starts builds and timers, and decides gRPC operations.
  Actions NextActionsLocked() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_);
  void ScheduleTimerLocked(absl::Time when) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_);
  bool StoppingLocked() const ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_) {
    return cancelled_ || draining_ || !failure_.ok();
  }

  // The call's, valid until OnDone; its cancellation stops a build.
  const grpc::CallbackServerContext* const context_;
  const proto::ParsedMapRequest request_;
  ImageQueue* const image_queue_;
  WorkerPool* const map_pool_;
  TaskTimer* const timer_;
  MapWatchRegistry* const registry_;
  WorkTracker* const work_;
  const MapWatchOptions options_;
  FrameListenerRegistry::Handle listener_;  // reset in OnDone, before deletion
  bool registered_ = false;                 // with registry_; set in the constructor only

  absl::Mutex mutex_;
  // The map being written, serialized (the method is raw: see
  // raw_messages.h); filled by Build, which runs only while no write is in
  // flight.
  grpc::ByteBuffer writing_;
  bool dirty_ ABSL_GUARDED_BY(mutex_) = false;  // a new frame may change the map
  bool building_ ABSL_GUARDED_BY(mutex_) = false;
  bool write_in_flight_ ABSL_GUARDED_BY(mutex_) = false;
  bool metadata_in_flight_ ABSL_GUARDED_BY(mutex_) = false;
  bool timer_pending_ ABSL_GUARDED_BY(mutex_) = false;
  bool timer_cancel_tried_ ABSL_GUARDED_BY(mutex_) = false;
  TaskTimer::TaskId timer_id_ ABSL_GUARDED_BY(mutex_) = 0;
  absl::Time last_build_started_ ABSL_GUARDED_BY(mutex_) = absl::InfinitePast();
  bool cancelled_ ABSL_GUARDED_BY(mutex_) = false;  // by the client, or a write failed
  bool draining_ ABSL_GUARDED_BY(mutex_) = false;
  absl::Status failure_ ABSL_GUARDED_BY(mutex_);  // a build failed: the call's status
  bool finished_ ABSL_GUARDED_BY(mutex_) = false;
};

}  // namespace locus::server::internal

#endif  // LOCUS_SERVER_INTERNAL_MAP_WATCH_REACTOR_H_
