#include "server/image_queue.h"

#include <algorithm>
#include <iostream>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/status_macros.h"

namespace locus::server {
namespace {

// Newest acquisition first; ties: larger frame_id first (FrameStore::List's
// order).
bool NewerThan(const core::PreprocessedFrame& a, const core::PreprocessedFrame& b) {
  if (a.frame.acquired_ns != b.frame.acquired_ns) {
    return a.frame.acquired_ns > b.frame.acquired_ns;
  }
  return a.frame.frame_id > b.frame.frame_id;
}

}  // namespace

ImageQueue::ImageQueue(std::unique_ptr<storage::FrameStore> store, core::PreprocessOptions options)
    : store_(std::move(store)), options_(options) {}

absl::StatusOr<std::unique_ptr<ImageQueue>> ImageQueue::Create(
    std::unique_ptr<storage::FrameStore> store, core::PreprocessOptions options) {
  if (store == nullptr) return absl::InvalidArgumentError("store: null FrameStore");
  std::unique_ptr<ImageQueue> queue(new ImageQueue(std::move(store), options));
  LOCUS_ASSIGN_OR_RETURN(std::vector<storage::FrameSummary> summaries, queue->store_->List());
  absl::MutexLock lock(&queue->mutex_);
  queue->frames_.reserve(summaries.size());
  for (const storage::FrameSummary& summary : summaries) {
    absl::StatusOr<core::RangeFrame> frame = queue->store_->Get(summary.key);
    absl::StatusOr<core::PreprocessedFrame> preprocessed =
        frame.ok() ? core::PreprocessFrame(*std::move(frame), options) : frame.status();
    if (!preprocessed.ok()) {
      ++queue->skipped_at_startup_;
      std::cerr << "locus-server: warning: skipping stored frame (" << summary.key.source_id << ", "
                << summary.key.frame_id << "): " << preprocessed.status() << "\n";
      continue;
    }
    queue->InsertLocked(std::make_shared<const core::PreprocessedFrame>(*std::move(preprocessed)));
  }
  return queue;
}

absl::StatusOr<bool> ImageQueue::Ingest(core::RangeFrame frame) {
  absl::StatusOr<core::PreprocessedFrame> preprocessed =
      core::PreprocessFrame(std::move(frame), options_);
  if (!preprocessed.ok()) {
    CountRefused();
    return preprocessed.status();
  }
  absl::StatusOr<bool> newly_stored = store_->Put(preprocessed->frame);
  if (!newly_stored.ok()) {
    CountRefused();
    return newly_stored.status();
  }
  // A duplicate is already in the list (loaded at start-up or stored
  // earlier): the stored frame is left as it was.
  if (!*newly_stored) return false;
  auto shared = std::make_shared<const core::PreprocessedFrame>(*std::move(preprocessed));
  {
    absl::MutexLock lock(&mutex_);
    InsertLocked(shared);
    ++counters_.frames_stored;
  }
  // Outside the lock: a listener may take a Snapshot.
  frame_listeners_.Notify(*shared);
  return true;
}

void ImageQueue::InsertLocked(std::shared_ptr<const core::PreprocessedFrame> frame) {
  // Frames usually arrive newest first, so the position is near the front.
  auto position = std::upper_bound(
      frames_.begin(), frames_.end(), frame,
      [](const std::shared_ptr<const core::PreprocessedFrame>& a,
         const std::shared_ptr<const core::PreprocessedFrame>& b) { return NewerThan(*a, *b); });
  frames_.insert(position, std::move(frame));
}

std::vector<std::shared_ptr<const core::PreprocessedFrame>> ImageQueue::Snapshot(
    std::string_view source_id, int max_images) const {
  std::vector<std::shared_ptr<const core::PreprocessedFrame>> snapshot;
  absl::MutexLock lock(&mutex_);
  const std::size_t cap = max_images > 0 ? static_cast<std::size_t>(max_images) : frames_.size();
  snapshot.reserve(std::min(cap, frames_.size()));
  for (const auto& frame : frames_) {
    if (snapshot.size() >= cap) break;
    if (!source_id.empty() && frame->frame.source_id != source_id) continue;
    snapshot.push_back(frame);
  }
  return snapshot;
}

std::vector<FrameInfo> ImageQueue::Infos(std::string_view source_id, int max_frames) const {
  std::vector<FrameInfo> infos;
  absl::MutexLock lock(&mutex_);
  const std::size_t cap = max_frames > 0 ? static_cast<std::size_t>(max_frames) : frames_.size();
  for (const auto& frame : frames_) {
    if (infos.size() >= cap) break;
    if (!source_id.empty() && frame->frame.source_id != source_id) continue;
    infos.push_back(storage::InfoOf(*frame));
  }
  return infos;
}

absl::StatusOr<std::shared_ptr<const core::PreprocessedFrame>> ImageQueue::Load(
    const storage::FrameKey& key) const {
  absl::MutexLock lock(&mutex_);
  for (const auto& frame : frames_) {
    if (frame->frame.source_id == key.source_id && frame->frame.frame_id == key.frame_id) {
      return frame;
    }
  }
  return absl::NotFoundError(
      absl::StrCat("frame ", key.source_id, "/", key.frame_id, " is not stored"));
}

void ImageQueue::CountAcquired() {
  absl::MutexLock lock(&mutex_);
  ++counters_.images_acquired;
}

void ImageQueue::CountRefused() {
  absl::MutexLock lock(&mutex_);
  ++counters_.frames_refused;
}

void ImageQueue::CountMapServed(const core::ElevationMap& map) {
  absl::MutexLock lock(&mutex_);
  ++counters_.maps_built;
  counters_.points_computed +=
      static_cast<uint64_t>(map.stats.cells_known + map.stats.cells_occluded);
}

ImageQueueCounters ImageQueue::counters() const {
  absl::MutexLock lock(&mutex_);
  return counters_;
}

std::size_t ImageQueue::size() const {
  absl::MutexLock lock(&mutex_);
  return frames_.size();
}

}  // namespace locus::server
