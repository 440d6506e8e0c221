#ifndef LOCUS_SERVER_IMAGE_QUEUE_H_
#define LOCUS_SERVER_IMAGE_QUEUE_H_

#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "core/preprocessed_frame.h"
#include "core/range_frame.h"
#include "server/frame_cache.h"
#include "server/frame_listeners.h"
#include "server/server_options.h"
#include "server/service_stats.h"
#include "server/subimage_query.h"
#include "server/subimage_selector.h"
#include "storage/frame_info.h"
#include "storage/frame_store.h"

namespace locus::server {

// A stored frame's metadata, pixels aside (key, acquisition time, poses,
// scanner, world bounding box): see storage/frame_info.h.
using FrameInfo = storage::FrameInfo;

// The Image Queue Manager: preprocesses frames, stores them durably in a
// FrameStore (preprocessed, so a restart does not redo it), keeps every
// stored frame's metadata (FrameInfo) in memory, newest acquisition first,
// and the decoded pixels of the most recently used frames in a cache within
// a RAM budget; a frame not cached is read back from the store. Frames the
// store's retention policy reclaims are dropped from both.
//
// Thread-safe. Preprocessing, storage and store reads run on the caller's
// thread (a worker, never a gRPC callback thread); the lock is held only to
// update or copy the lists, so a map request's Load never waits for a
// frame being preprocessed or stored.
class ImageQueue {
 public:
  static constexpr std::size_t kDefaultCacheBytes = std::size_t{256} << 20;

  static constexpr int64_t kDefaultMaxClockAheadNs = kDefaultMaxClockAheadS * 1'000'000'000;

  // Takes the store and lists its frames' metadata (no pixels are read, no
  // frame is preprocessed again), so a restarted server serves the maps it
  // served before. Fails with the store's status when it cannot be listed.
  // `cache_bytes`: the RAM budget for decoded frames (0: none cached).
  // `max_clock_ahead_ns`: how far past the server's clock a frame's
  // acquisition time may lie.
  static absl::StatusOr<std::unique_ptr<ImageQueue>> Create(
      std::unique_ptr<storage::FrameStore> store, core::PreprocessOptions options = {},
      std::size_t cache_bytes = kDefaultCacheBytes,
      int64_t max_clock_ahead_ns = kDefaultMaxClockAheadNs);

  ImageQueue(const ImageQueue&) = delete;
  ImageQueue& operator=(const ImageQueue&) = delete;
  // Stops hearing the store's changes first (they call into the queue).
  ~ImageQueue();

  // Preprocesses `frame` (INVALID_ARGUMENT naming the field when it is
  // inconsistent, or acquired_ns when it lies more than the clock
  // tolerance ahead of the server's clock), stores it durably and makes it
  // visible to Infos, Load and SelectSubimages; drops the frames the store reclaimed to make room.
  // Returns true when newly stored (also in place of a damaged record of
  // the same frame, which it replaces), false when the same frame was
  // already stored (nothing changes). The store's status when it is not stored:
  // ALREADY_EXISTS for another frame under its (source_id, frame_id),
  // OUT_OF_RANGE when retention would reclaim it at once, RESOURCE_EXHAUSTED
  // or UNAVAILABLE when the store cannot write. Counts the frame as stored or
  // refused.
  absl::StatusOr<bool> Ingest(core::RangeFrame frame);

  // OK while the store can write; otherwise why not (see
  // FrameStore::CheckWritable, which also tries to recover).
  absl::Status CheckStoreWritable() const { return store_->CheckWritable(); }

  // The metadata of the stored frames of `source_id` (every source when
  // empty), newest acquisition first (ties: larger frame_id first), at most
  // `max_frames` (0: no cap). Cheap: no pixels are read.
  std::vector<FrameInfo> Infos(std::string_view source_id = {}, int max_frames = 0) const;

  // The preprocessed frame stored under `key`, in its CachedFormOf (no raw
  // counts, reflectance or rejection reasons), shared and immutable (it stays
  // valid however long the caller holds it). NOT_FOUND when it is not stored
  // (never was, or was reclaimed); the store's status when it cannot be read.
  absl::StatusOr<std::shared_ptr<const core::PreprocessedFrame>> Load(
      const storage::FrameKey& key) const;

  // Registers `listener`, called after each newly stored frame is visible
  // to Infos (see FrameListenerRegistry for the thread and the rules).
  // Unregistered when the handle is destroyed; the queue must outlive it.
  FrameListenerRegistry::Handle AddFrameListener(FrameListenerRegistry::Listener listener) {
    return frame_listeners_.Add(std::move(listener));
  }

  // The subimage query, geometry only (SubimageSelector::Select): the
  // frames that see the region's prism, newest first, with their
  // rectangles, pixels left null.
  SubimageSelection SelectSubimages(const SubimageQuery& query) const {
    return selector_.Select(query);
  }
  // The frames over the region before any rectangle is worked out
  // (SubimageSelector::Candidates): what a map examines newest first.
  SubimageCandidates SelectCandidates(const SubimageQuery& query) const {
    return selector_.Candidates(query);
  }
  // Loads the pixels of selected subimages (Load); one reclaimed since it
  // was selected, or unreadable (warned on stderr), is dropped.
  std::vector<FrameSubimage> LoadSubimages(std::vector<FrameSubimage> subimages) const;

  // The service's counters (GetStats); Ingest counts frames stored and
  // refused, the handlers the rest.
  ServiceStats& stats() { return stats_; }
  const ServiceStats& stats() const { return stats_; }

  // Passes what other writers of a shared store change (FrameStore::
  // WatchChanges), once this queue has applied it, to `listener` on the
  // store's thread: the server re-reads the source states it names. An
  // empty listener stops the calls, waiting for one in progress.
  void ForwardStoreChanges(storage::StoreChangeListener listener);

  // Frames stored (their metadata held; pixels cached or on disk).
  std::size_t size() const;
  FrameCacheUsage cache_usage() const;

 private:
  using Id = std::pair<std::string, uint64_t>;

  ImageQueue(std::unique_ptr<storage::FrameStore> store, core::PreprocessOptions options,
             std::size_t cache_bytes, int64_t max_clock_ahead_ns);

  // INVALID_ARGUMENT naming acquired_ns (core::FieldError) when it lies
  // more than max_clock_ahead_ns_ after the server's clock.
  absl::Status CheckNotAheadOfClock(const core::RangeFrame& frame) const;

  // Load() for a subimage: null when the frame cannot be used, a
  // warning on stderr unless it was merely reclaimed (NOT_FOUND) meanwhile.
  std::shared_ptr<const core::PreprocessedFrame> LoadOrWarn(const storage::FrameKey& key) const;

  // What other replicas over a shared store changed (FrameStore::
  // WatchChanges; image_queue_changes.cc): frames they stored become visible
  // here and their listeners are told, as for a frame ingested here; frames
  // they reclaimed are dropped; a resync compares the store's list.
  void ApplyStoreChanges(const storage::StoreChanges& changes);
  void AddStoredElsewhere(const storage::FrameKey& key);
  void Resync();

  // Adds a frame's info unless it is held already (false then).
  bool InsertLocked(FrameInfo info) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_);
  void DropLocked(const std::vector<storage::FrameKey>& keys) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_);

  const std::unique_ptr<storage::FrameStore> store_;
  const core::PreprocessOptions options_;
  const int64_t max_clock_ahead_ns_;
  FrameListenerRegistry frame_listeners_;

  mutable absl::Mutex mutex_;
  // Every stored frame, newest acquisition first; ties: larger frame_id
  // first. A deque: the newest frame is inserted at (or near) the front in
  // O(1), where a vector would move every FrameInfo.
  std::deque<FrameInfo> infos_ ABSL_GUARDED_BY(mutex_);
  std::set<Id> stored_ ABSL_GUARDED_BY(mutex_);
  // Load() fills it on a miss, hence mutable.
  mutable FrameCache cache_ ABSL_GUARDED_BY(mutex_);
  // Every held frame's footprint (its own lock, taken after mutex_ when
  // both are).
  SubimageSelector selector_;
  ServiceStats stats_;
  // Held across a call of forward_ (ForwardStoreChanges waits for it).
  absl::Mutex forward_mutex_;
  storage::StoreChangeListener forward_ ABSL_GUARDED_BY(forward_mutex_);
};

}  // namespace locus::server

#endif  // LOCUS_SERVER_IMAGE_QUEUE_H_
