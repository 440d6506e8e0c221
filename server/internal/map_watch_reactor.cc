#include "server/internal/map_watch_reactor.h"

#include <string>
#include <utility>

#include "absl/strings/str_cat.h"
#include "proto/watch_metadata.h"
#include "server/internal/call_cancellation.h"
#include "server/internal/map_job.h"
#include "server/internal/raw_messages.h"
#include "server/status_conversion.h"

namespace locus::server::internal {

absl::Status MapWatchRegistry::TryAdd(MapWatchReactor* watch) {
  absl::MutexLock lock(&mutex_);
  if (draining_) {
    return absl::UnavailableError(
        "WatchElevationMap: locus-server is shutting down; watch again when it is back");
  }
  if (static_cast<int>(watches_.size()) >= max_watches_) {
    return absl::ResourceExhaustedError(
        absl::StrCat("WatchElevationMap: the server already serves its maximum of ", max_watches_,
                     " watches (--max_watches); retry later"));
  }
  watches_.insert(watch);
  return absl::OkStatus();
}

void MapWatchRegistry::Remove(MapWatchReactor* watch) {
  absl::MutexLock lock(&mutex_);
  watches_.erase(watch);
}

void MapWatchRegistry::DrainAll() {
  std::vector<std::pair<MapWatchReactor*, MapWatchReactor::Actions>> to_perform;
  {
    absl::MutexLock lock(&mutex_);
    draining_ = true;
    for (MapWatchReactor* watch : watches_) {
      MapWatchReactor::Actions actions = watch->StartDraining();
      // Without a decided operation the watch may finish (and be deleted)
      // on another thread as soon as the lock is released: not touched again.
      if (actions.any()) to_perform.emplace_back(watch, std::move(actions));
    }
  }
  for (auto& [watch, actions] : to_perform) watch->Perform(std::move(actions));
}

void MapWatchRegistry::CountFrame(bool triggering) {
  absl::MutexLock lock(&counters_mutex_);
  ++(triggering ? counters_.frames_triggering : counters_.frames_ignored);
}

void MapWatchRegistry::CountMapSent() {
  absl::MutexLock lock(&counters_mutex_);
  ++counters_.maps_sent;
}

void MapWatchRegistry::CountPoolFullRetry() {
  absl::MutexLock lock(&counters_mutex_);
  ++counters_.pool_full_retries;
}

MapWatchCounters MapWatchRegistry::counters() const {
  MapWatchCounters counters;
  {
    absl::MutexLock lock(&counters_mutex_);
    counters = counters_;
  }
  absl::MutexLock lock(&mutex_);
  counters.open = static_cast<int>(watches_.size());
  return counters;
}

MapWatchReactor::MapWatchReactor(grpc::CallbackServerContext* context,
                                 proto::ParsedMapRequest request, ImageQueue* image_queue,
                                 WorkerPool* map_pool, TaskTimer* timer, MapWatchRegistry* registry,
                                 WorkTracker* work, MapWatchOptions options)
    : context_(context),
      request_(std::move(request)),
      image_queue_(image_queue),
      map_pool_(map_pool),
      timer_(timer),
      registry_(registry),
      work_(work),
      options_(std::move(options)) {
  const absl::Status added = registry_->TryAdd(this);
  if (!added.ok()) {
    {
      absl::MutexLock lock(&mutex_);
      finished_ = true;
    }
    Finish(ToGrpcStatus(added));
    return;
  }
  registered_ = true;
  {
    absl::MutexLock lock(&mutex_);
    metadata_in_flight_ = true;
  }
  // Tells the client the watch is live before any map exists.
  context->AddInitialMetadata(proto::kWatchAcceptedMetadataKey, "1");
  StartSendInitialMetadata();
  // Listening before looking at the queue: a frame stored in between is
  // heard, not missed.
  listener_ = image_queue_->AddFrameListener(
      [this](const core::PreprocessedFrame& frame) { OnFrameStored(frame); });
  const bool any_frame = !image_queue_->Infos(request_.source_id, 1).empty();
  Actions actions;
  {
    absl::MutexLock lock(&mutex_);
    dirty_ = dirty_ || any_frame;  // the current map, at once
    actions = NextActionsLocked();
  }
  Perform(std::move(actions));
}

void MapWatchReactor::OnFrameStored(const core::PreprocessedFrame& frame) {
  // The map the next build would make uses the frame, or it cannot change.
  const bool triggering =
      MapWouldUseFrame(request_, *image_queue_, {frame.frame.source_id, frame.frame.frame_id},
                       options_.solver.band_margin_m, options_.map_budget.max_frames);
  registry_->CountFrame(triggering);
  if (!triggering) return;
  Actions actions;
  {
    absl::MutexLock lock(&mutex_);
    if (finished_) return;
    dirty_ = true;
    actions = NextActionsLocked();
  }
  Perform(std::move(actions));
}

void MapWatchReactor::Build() {
  {
    absl::MutexLock lock(&mutex_);
    // Frames stored from here on mark the watch dirty for the next build.
    dirty_ = false;
  }
  absl::StatusOr<MapJob> job =
      SelectMapJob(request_, *image_queue_, options_.solver.band_margin_m, options_.map_budget,
                   options_.corrections ? options_.corrections() : ElevationCorrections{});
  core::LocusSolverOptions solver = options_.solver;
  solver.cancellation = CallCancellation(context_, "WatchElevationMap");
  absl::StatusOr<BuiltMap> map =
      job.ok() ? BuildMap(*job, *image_queue_, solver) : absl::StatusOr<BuiltMap>(job.status());
  if (map.ok()) {
    v1::ElevationMap message;
    proto::ElevationMapToProto(map->map, request_.reference_frame, &message);
    SetCorrectionStatistics(*map, message.mutable_stats());
    if (!SerializeRawMessage(message, &writing_)) {
      map = absl::InternalError("WatchElevationMap: the map could not be serialized");
    }
  }

  bool sent = false;
  Actions actions;
  {
    absl::MutexLock lock(&mutex_);
    building_ = false;
    if (!map.ok()) {
      if (failure_.ok()) failure_ = map.status();
    } else if (!StoppingLocked()) {
      write_in_flight_ = true;
      actions.start_write = true;
      sent = true;
    }
    Actions next = NextActionsLocked();
    actions.finish = next.finish;
    actions.finish_status = std::move(next.finish_status);
  }
  if (sent) {
    image_queue_->stats().CountMapServed(map->map);
    image_queue_->stats().CountSubimages(map->subimages, map->bytes_saved_by_subimaging);
    registry_->CountMapSent();
  }
  Perform(std::move(actions));
}

void MapWatchReactor::OnTimer() {
  Actions actions;
  {
    absl::MutexLock lock(&mutex_);
    timer_pending_ = false;
    actions = NextActionsLocked();
  }
  Perform(std::move(actions));
}

void MapWatchReactor::OnSendInitialMetadataDone(bool ok) {
  Actions actions;
  {
    absl::MutexLock lock(&mutex_);
    metadata_in_flight_ = false;
    if (!ok) cancelled_ = true;
    actions = NextActionsLocked();
  }
  Perform(std::move(actions));
}

void MapWatchReactor::OnWriteDone(bool ok) {
  Actions actions;
  {
    absl::MutexLock lock(&mutex_);
    write_in_flight_ = false;
    if (!ok) cancelled_ = true;  // the client is gone
    actions = NextActionsLocked();
  }
  Perform(std::move(actions));
}

void MapWatchReactor::OnCancel() {
  Actions actions;
  {
    absl::MutexLock lock(&mutex_);
    cancelled_ = true;
    actions = NextActionsLocked();
  }
  Perform(std::move(actions));
}

MapWatchReactor::Actions MapWatchReactor::StartDraining() {
  absl::MutexLock lock(&mutex_);
  draining_ = true;
  return NextActionsLocked();
}

void MapWatchReactor::OnDone() {
  // No listener call runs once this returns; the reactor can go.
  listener_.Reset();
  if (registered_) registry_->Remove(this);
  work_->End();
  delete this;
}

void MapWatchReactor::ScheduleTimerLocked(absl::Time when) {
  timer_pending_ = true;
  timer_cancel_tried_ = false;
  timer_id_ = timer_->RunAt(when, [this] { OnTimer(); });
}

MapWatchReactor::Actions MapWatchReactor::NextActionsLocked() {
  Actions actions;
  if (finished_) return actions;
  if (StoppingLocked()) {
    // A timer that has not started never will: no need to wait for it.
    if (timer_pending_ && !timer_cancel_tried_) {
      timer_cancel_tried_ = true;
      if (timer_->Cancel(timer_id_)) timer_pending_ = false;
    }
    if (!building_ && !write_in_flight_ && !metadata_in_flight_ && !timer_pending_) {
      finished_ = true;
      actions.finish = true;
      if (!failure_.ok()) {
        actions.finish_status = ToGrpcStatus(failure_);
      } else if (cancelled_) {
        actions.finish_status =
            grpc::Status(grpc::StatusCode::CANCELLED, "WatchElevationMap cancelled");
      } else {
        actions.finish_status = ToGrpcStatus(absl::UnavailableError(
            "WatchElevationMap: locus-server is shutting down; watch again when it is back"));
      }
    }
    return actions;
  }
  if (!dirty_ || building_ || write_in_flight_ || timer_pending_) return actions;
  const absl::Time now = absl::Now();
  const absl::Time earliest = last_build_started_ + options_.min_interval;
  if (now < earliest) {
    ScheduleTimerLocked(earliest);
    return actions;
  }
  building_ = true;
  last_build_started_ = now;
  if (!map_pool_->TrySubmit([this] { Build(); })) {
    // Unlike a one-shot request, a watch waits for room rather than failing.
    building_ = false;
    last_build_started_ = absl::InfinitePast();
    ScheduleTimerLocked(now + options_.retry_when_pool_full);
    registry_->CountPoolFullRetry();
  }
  return actions;
}

void MapWatchReactor::Perform(Actions actions) {
  // While a decided write is outstanding nothing else can finish the call,
  // so `this` stays valid until the last call below.
  if (actions.start_write) StartWrite(&writing_);
  if (actions.finish) Finish(std::move(actions.finish_status));
}

}  // namespace locus::server::internal
