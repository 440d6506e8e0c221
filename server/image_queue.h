#ifndef LOCUS_SERVER_IMAGE_QUEUE_H_
#define LOCUS_SERVER_IMAGE_QUEUE_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string_view>
#include <utility>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "core/elevation_map.h"
#include "core/preprocessed_frame.h"
#include "core/range_frame.h"
#include "server/frame_listeners.h"
#include "storage/frame_info.h"
#include "storage/frame_store.h"

namespace locus::server {

// A stored frame's metadata, pixels aside (key, acquisition time, poses,
// scanner, world bounding box): see storage/frame_info.h.
using FrameInfo = storage::FrameInfo;

// Counters behind GetStats (the paper's Table 1). Monotonic since start-up.
struct ImageQueueCounters {
  uint64_t images_acquired = 0;  // frames received on StreamFrames (good, bad, duplicate)
  uint64_t frames_stored = 0;    // frames newly stored by this process
  uint64_t frames_refused = 0;   // frames refused (not stored): invalid or not storable
  uint64_t maps_built = 0;       // elevation maps served
  uint64_t points_computed = 0;  // KNOWN + OCCLUDED cells over every map served
};

// The Image Queue Manager, foundation version: preprocesses frames, stores
// them durably in a FrameStore, and keeps every stored frame preprocessed in
// memory, newest acquisition first, for the Local Terrain Mapper.
//
// Thread-safe. Preprocessing and storage run on the caller's thread (a
// worker, never a gRPC callback thread); the lock is held only to insert a
// frame or copy the list, so a map request's Snapshot never waits for a
// frame being preprocessed or stored.
class ImageQueue {
 public:
  // Takes the store and loads and preprocesses every frame in it, so a
  // restarted server serves the maps it served before. Fails with the
  // store's status when it cannot be listed; a record that cannot be read
  // or preprocessed is skipped with a warning on stderr (skipped_at_startup()).
  static absl::StatusOr<std::unique_ptr<ImageQueue>> Create(
      std::unique_ptr<storage::FrameStore> store, core::PreprocessOptions options = {});

  ImageQueue(const ImageQueue&) = delete;
  ImageQueue& operator=(const ImageQueue&) = delete;

  // Preprocesses `frame` (INVALID_ARGUMENT naming the field when it is
  // inconsistent), stores it durably (the store's status on failure) and
  // makes it visible to Snapshot. Returns true when newly stored, false when
  // its (source_id, frame_id) was already stored (nothing changes). Counts
  // the frame as stored or refused.
  absl::StatusOr<bool> Ingest(core::RangeFrame frame);

  // Frames of `source_id` (every source when empty), newest acquisition
  // first (ties: larger frame_id first), at most `max_images` of them (0: no
  // cap). The frames are immutable and shared; the snapshot stays valid
  // whatever arrives afterwards.
  std::vector<std::shared_ptr<const core::PreprocessedFrame>> Snapshot(std::string_view source_id,
                                                                       int max_images) const;

  // The metadata of the stored frames of `source_id` (every source when
  // empty), newest acquisition first (ties: larger frame_id first), at most
  // `max_frames` (0: no cap). Cheap: no pixels are read.
  std::vector<FrameInfo> Infos(std::string_view source_id = {}, int max_frames = 0) const;

  // The preprocessed frame stored under `key`, shared and immutable (it stays
  // valid however long the caller holds it). NOT_FOUND when it is not stored
  // (never was, or was reclaimed); the store's status when it cannot be read.
  absl::StatusOr<std::shared_ptr<const core::PreprocessedFrame>> Load(
      const storage::FrameKey& key) const;

  // Registers `listener`, called after each newly stored frame is visible
  // to Snapshot (see FrameListenerRegistry for the thread and the rules).
  // Unregistered when the handle is destroyed; the queue must outlive it.
  FrameListenerRegistry::Handle AddFrameListener(FrameListenerRegistry::Listener listener) {
    return frame_listeners_.Add(std::move(listener));
  }

  // Counter updates for what the service sees outside Ingest.
  void CountAcquired();
  void CountRefused();
  void CountMapServed(const core::ElevationMap& map);

  ImageQueueCounters counters() const;
  // Frames held (stored and preprocessed).
  std::size_t size() const;
  int skipped_at_startup() const { return skipped_at_startup_; }

 private:
  ImageQueue(std::unique_ptr<storage::FrameStore> store, core::PreprocessOptions options);

  void InsertLocked(std::shared_ptr<const core::PreprocessedFrame> frame)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_);

  const std::unique_ptr<storage::FrameStore> store_;
  const core::PreprocessOptions options_;
  int skipped_at_startup_ = 0;
  FrameListenerRegistry frame_listeners_;

  mutable absl::Mutex mutex_;
  // Newest acquisition first; ties: larger frame_id first.
  std::vector<std::shared_ptr<const core::PreprocessedFrame>> frames_ ABSL_GUARDED_BY(mutex_);
  ImageQueueCounters counters_ ABSL_GUARDED_BY(mutex_);
};

}  // namespace locus::server

#endif  // LOCUS_SERVER_IMAGE_QUEUE_H_
