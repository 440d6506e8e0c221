// ImageQueue's side of a store shared by replicas (FrameStore::WatchChanges):
// what the others store and reclaim becomes what this queue holds.

#include <iostream>
#include <set>
#include <utility>

#include "server/image_queue.h"

namespace locus::server {

void ImageQueue::ApplyStoreChanges(const storage::StoreChanges& changes) {
  if (changes.resync) Resync();
  if (!changes.reclaimed.empty()) {
    absl::MutexLock lock(&mutex_);
    DropLocked(changes.reclaimed);
  }
  for (const storage::FrameKey& key : changes.stored) AddStoredElsewhere(key);
  absl::MutexLock lock(&forward_mutex_);
  if (forward_) forward_(changes);
}

void ImageQueue::ForwardStoreChanges(storage::StoreChangeListener listener) {
  absl::MutexLock lock(&forward_mutex_);
  forward_ = std::move(listener);
}

// Reads the frame (its pixels give the same footprint as on the replica
// that ingested it), makes it visible and tells the listeners (watches).
void ImageQueue::AddStoredElsewhere(const storage::FrameKey& key) {
  {
    absl::MutexLock lock(&mutex_);
    if (stored_.contains({key.source_id, key.frame_id})) return;
  }
  // With its index entry: its record size and receive time, as the
  // replica that ingested it holds them.
  absl::StatusOr<storage::StoredFrame> stored = store_->GetStored(key);
  if (!stored.ok()) {
    if (!absl::IsNotFound(stored.status())) {  // NOT_FOUND: reclaimed since
      std::cerr << "locus-server: warning: a frame another replica stored, " << key.source_id << "/"
                << key.frame_id << ", cannot be read: " << stored.status() << "\n";
    }
    return;
  }
  auto shared =
      std::make_shared<const core::PreprocessedFrame>(CachedFormOf(std::move(stored->frame)));
  auto geometry = std::make_shared<const FrameGeometry>(GeometryOf(*shared));
  {
    absl::MutexLock lock(&mutex_);
    if (!InsertLocked(std::move(stored->info))) return;
    selector_.Add(std::move(geometry));
    cache_.Insert(key, shared);
  }
  frame_listeners_.Notify(*shared);
}

// Notifications may have been lost: the store's list is the truth. Frames
// ingested here while it is read are neither dropped (only frames held
// before the list was taken can be) nor added twice (InsertLocked).
void ImageQueue::Resync() {
  std::set<Id> held_before;
  {
    absl::MutexLock lock(&mutex_);
    held_before = stored_;
  }
  absl::StatusOr<std::vector<FrameInfo>> listed = store_->List();
  if (!listed.ok()) {
    std::cerr << "locus-server: warning: cannot list the store to catch up with the other "
                 "replicas: "
              << listed.status() << "\n";
    return;
  }
  std::set<Id> now;
  for (const FrameInfo& info : *listed) now.insert({info.key.source_id, info.key.frame_id});
  std::vector<storage::FrameKey> gone;
  for (const Id& id : held_before) {
    if (!now.contains(id)) gone.push_back({id.first, id.second});
  }
  absl::MutexLock lock(&mutex_);
  DropLocked(gone);
  for (FrameInfo& info : *listed) {
    auto geometry = std::make_shared<const FrameGeometry>(GeometryOf(info));
    if (InsertLocked(std::move(info))) selector_.Add(std::move(geometry));
  }
}

}  // namespace locus::server
