#include "server/image_queue.h"

#include <algorithm>
#include <iostream>
#include <iterator>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "core/field_error.h"
#include "core/status_macros.h"

namespace locus::server {
namespace {

// Newest acquisition first; ties: larger frame_id first (FrameStore::List's
// order).
bool NewerThan(const FrameInfo& a, const FrameInfo& b) {
  if (a.acquired_ns != b.acquired_ns) return a.acquired_ns > b.acquired_ns;
  if (a.key.frame_id != b.key.frame_id) return a.key.frame_id > b.key.frame_id;
  return a.key.source_id < b.key.source_id;
}

absl::Status NotStored(const storage::FrameKey& key) {
  return absl::NotFoundError(
      absl::StrCat("frame ", key.source_id, "/", key.frame_id, " is not stored"));
}

}  // namespace

ImageQueue::ImageQueue(std::unique_ptr<storage::FrameStore> store, core::PreprocessOptions options,
                       std::size_t cache_bytes, int64_t max_clock_ahead_ns)
    : store_(std::move(store)),
      options_(std::move(options)),
      max_clock_ahead_ns_(max_clock_ahead_ns),
      cache_(cache_bytes) {}

absl::StatusOr<std::unique_ptr<ImageQueue>> ImageQueue::Create(
    std::unique_ptr<storage::FrameStore> store, core::PreprocessOptions options,
    std::size_t cache_bytes, int64_t max_clock_ahead_ns) {
  if (store == nullptr) return absl::InvalidArgumentError("store: null FrameStore");
  if (max_clock_ahead_ns <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("--max_clock_ahead_s: must be > 0, got ", max_clock_ahead_ns, " ns"));
  }
  std::unique_ptr<ImageQueue> queue(
      new ImageQueue(std::move(store), std::move(options), cache_bytes, max_clock_ahead_ns));
  LOCUS_ASSIGN_OR_RETURN(std::vector<FrameInfo> infos, queue->store_->List());
  {
    absl::MutexLock lock(&queue->mutex_);
    for (const FrameInfo& info : infos)
      queue->stored_.insert({info.key.source_id, info.key.frame_id});
    // List is newest first already.
    queue->infos_.assign(std::make_move_iterator(infos.begin()),
                         std::make_move_iterator(infos.end()));
    // No pixels at start-up: footprints from the metadata (coarser, as safe).
    for (const FrameInfo& info : queue->infos_) {
      queue->selector_.Add(std::make_shared<const FrameGeometry>(GeometryOf(info)));
    }
  }
  ImageQueue* const self = queue.get();
  queue->store_->WatchChanges(
      [self](const storage::StoreChanges& changes) { self->ApplyStoreChanges(changes); });
  return queue;
}

ImageQueue::~ImageQueue() { store_->WatchChanges({}); }

absl::Status ImageQueue::CheckNotAheadOfClock(const core::RangeFrame& frame) const {
  const int64_t now_ns = absl::ToUnixNanos(absl::Now());
  // now_ns > 0, so the difference cannot overflow.
  if (frame.acquired_ns <= now_ns || frame.acquired_ns - now_ns <= max_clock_ahead_ns_) {
    return absl::OkStatus();
  }
  constexpr int64_t kSecondNs = 1'000'000'000;
  return core::FieldError(
      "acquired_ns",
      absl::StrCat(frame.acquired_ns, " is ", (frame.acquired_ns - now_ns) / kSecondNs,
                   " s ahead of the server's clock (", now_ns,
                   " ns since the Unix epoch); at most ", max_clock_ahead_ns_ / kSecondNs,
                   " s ahead is accepted (--max_clock_ahead_s): check the bridge's clock"));
}

absl::StatusOr<bool> ImageQueue::Ingest(core::RangeFrame frame) {
  if (absl::Status in_time = CheckNotAheadOfClock(frame); !in_time.ok()) {
    stats_.CountRefused();
    return in_time;
  }
  absl::StatusOr<core::PreprocessedFrame> preprocessed =
      core::PreprocessFrame(std::move(frame), options_);
  if (!preprocessed.ok()) {
    stats_.CountRefused();
    return preprocessed.status();
  }
  absl::StatusOr<storage::PutResult> put = store_->Put(*preprocessed);
  if (!put.ok()) {
    stats_.CountRefused();
    return put.status();
  }
  // A duplicate is already in the list (loaded at start-up or stored
  // earlier): the stored frame is left as it was.
  if (!put->newly_stored) return false;
  auto shared =
      std::make_shared<const core::PreprocessedFrame>(CachedFormOf(*std::move(preprocessed)));
  auto geometry = std::make_shared<const FrameGeometry>(GeometryOf(*shared));
  bool kept = false;
  {
    absl::MutexLock lock(&mutex_);
    // What it held of the damaged record this one replaced.
    if (put->replaced_damaged) DropLocked({{shared->frame.source_id, shared->frame.frame_id}});
    FrameInfo info = storage::InfoOf(*shared);
    info.stored_bytes = put->record_bytes;
    info.received_ns = put->received_ns;
    // (A resync may have listed it first.)
    if (InsertLocked(std::move(info))) selector_.Add(std::move(geometry));
    // The newest frames are the likeliest to be mapped next.
    cache_.Insert({shared->frame.source_id, shared->frame.frame_id}, shared);
    DropLocked(put->evicted);
    // A concurrent Put may have reclaimed it already.
    kept = stored_.contains({shared->frame.source_id, shared->frame.frame_id});
  }
  stats_.CountStored();
  // Outside the lock: a listener may read the queue.
  if (kept) frame_listeners_.Notify(*shared);
  return true;
}

bool ImageQueue::InsertLocked(FrameInfo info) {
  if (!stored_.insert({info.key.source_id, info.key.frame_id}).second) return false;
  // Frames usually arrive newest first, so the position is near the front.
  auto position = std::upper_bound(infos_.begin(), infos_.end(), info, NewerThan);
  infos_.insert(position, std::move(info));
  return true;
}

void ImageQueue::DropLocked(const std::vector<storage::FrameKey>& keys) {
  if (keys.empty()) return;
  std::set<Id> dropped;
  for (const storage::FrameKey& key : keys) {
    dropped.insert({key.source_id, key.frame_id});
    stored_.erase({key.source_id, key.frame_id});
    cache_.Erase(key);
    selector_.Remove(key);
  }
  std::erase_if(infos_, [&](const FrameInfo& info) {
    return dropped.contains({info.key.source_id, info.key.frame_id});
  });
}

std::shared_ptr<const core::PreprocessedFrame> ImageQueue::LoadOrWarn(
    const storage::FrameKey& key) const {
  absl::StatusOr<std::shared_ptr<const core::PreprocessedFrame>> frame = Load(key);
  if (frame.ok()) return *std::move(frame);
  if (!absl::IsNotFound(frame.status())) {  // NOT_FOUND: reclaimed meanwhile
    std::cerr << "locus-server: warning: leaving frame " << key.source_id << "/" << key.frame_id
              << " out: " << frame.status() << "\n";
  }
  return nullptr;
}

std::vector<FrameInfo> ImageQueue::Infos(std::string_view source_id, int max_frames) const {
  std::vector<FrameInfo> infos;
  absl::MutexLock lock(&mutex_);
  const std::size_t cap = max_frames > 0 ? static_cast<std::size_t>(max_frames) : infos_.size();
  for (const FrameInfo& info : infos_) {
    if (infos.size() >= cap) break;
    if (!source_id.empty() && info.key.source_id != source_id) continue;
    infos.push_back(info);
  }
  return infos;
}

absl::StatusOr<std::shared_ptr<const core::PreprocessedFrame>> ImageQueue::Load(
    const storage::FrameKey& key) const {
  {
    absl::MutexLock lock(&mutex_);
    if (!stored_.contains({key.source_id, key.frame_id})) return NotStored(key);
    if (auto cached = cache_.Find(key)) return cached;
  }
  // Read outside the lock: ingest and other lookups go on meanwhile.
  absl::StatusOr<core::PreprocessedFrame> frame = store_->Get(key);
  if (!frame.ok()) return frame.status();
  auto shared = std::make_shared<const core::PreprocessedFrame>(CachedFormOf(*std::move(frame)));
  absl::MutexLock lock(&mutex_);
  // Reclaimed while being read: the caller may still use it, but it is not
  // cached.
  if (stored_.contains({key.source_id, key.frame_id})) cache_.Insert(key, shared);
  return shared;
}

std::vector<FrameSubimage> ImageQueue::LoadSubimages(std::vector<FrameSubimage> subimages) const {
  std::vector<FrameSubimage> loaded;
  loaded.reserve(subimages.size());
  for (FrameSubimage& subimage : subimages) {
    if (subimage.frame == nullptr) {
      subimage.frame = LoadOrWarn(subimage.geometry->key);
      if (subimage.frame == nullptr) continue;
    }
    loaded.push_back(std::move(subimage));
  }
  return loaded;
}

std::size_t ImageQueue::size() const {
  absl::MutexLock lock(&mutex_);
  return infos_.size();
}

FrameCacheUsage ImageQueue::cache_usage() const {
  absl::MutexLock lock(&mutex_);
  return cache_.usage();
}

}  // namespace locus::server
