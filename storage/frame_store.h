#ifndef LOCUS_STORAGE_FRAME_STORE_H_
#define LOCUS_STORAGE_FRAME_STORE_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "core/polygon.h"
#include "core/preprocessed_frame.h"
#include "storage/frame_info.h"
#include "storage/retention_policy.h"

namespace locus::storage {

// What a Put did.
struct PutResult {
  // True when newly stored, false when the same frame was already stored
  // under its key (left as it was: re-sending is harmless).
  bool newly_stored = false;
  // True when newly stored in place of a damaged record under its key (one
  // that no longer decodes, its index entry intact and naming this frame):
  // a re-send heals it. The caller replaces what it kept of that frame.
  bool replaced_damaged = false;
  // Bytes of the stored record, and the server's clock when it was taken
  // (FrameInfo::received_ns) (when newly stored).
  uint64_t record_bytes = 0;
  int64_t received_ns = 0;
  // Frames the retention policy reclaimed to make room (oldest first); they
  // are gone from the store: the caller drops what it keeps of them.
  std::vector<FrameKey> evicted;
};

// A stored frame and its index entry (receive time and record size set).
struct StoredFrame {
  core::PreprocessedFrame frame;
  FrameInfo info;
};

// What a store holds now.
struct StoreUsage {
  uint64_t frames = 0;
  // Record bytes of the stored frames (what retention budgets count).
  uint64_t record_bytes = 0;
};

// What other writers of a shared store (server replicas over one database)
// changed: frames they stored and frames their retention reclaimed.
struct StoreChanges {
  std::vector<FrameKey> stored;
  std::vector<FrameKey> reclaimed;
  // Sources whose compensation or calibration a writer of the database's
  // SourceStateStore changed (this process's own writes included: the
  // state store is not the frame store): re-read them from it.
  std::vector<std::string> source_states;
  // Changes may have gone unheard (the store lost its way of hearing them
  // and has it back): compare List() with what you hold, and re-read every
  // source's state.
  bool resync = false;
};
using StoreChangeListener = std::function<void(const StoreChanges& changes)>;

// Where the Image Queue Manager keeps preprocessed frames. Implementations
// are thread-safe.
class FrameStore {
 public:
  virtual ~FrameStore() = default;

  // Stores a preprocessed frame (as PreprocessFrame made it) durably before
  // returning (the server acks only after this), then reclaims the oldest
  // frames beyond the retention policy. An OK answer means the frame is
  // stored (or was already). A store that can find a record damaged under
  // the key (RocksDB) replaces it with the same frame re-sent
  // (replaced_damaged). Errors, the frame not stored:
  //  * INVALID_ARGUMENT for an inconsistent frame;
  //  * ALREADY_EXISTS naming the key when another frame (other samples or
  //    tags) is stored under its key: the stored one is kept;
  //  * OUT_OF_RANGE naming frame.acquired_ns when retention would reclaim
  //    it as soon as it were stored (a late frame older than all kept);
  //  * RESOURCE_EXHAUSTED (no space left) or UNAVAILABLE (another I/O
  //    failure) when the store cannot write; see CheckWritable.
  virtual absl::StatusOr<PutResult> Put(const core::PreprocessedFrame& frame) = 0;

  // NOT_FOUND when the key is not stored (never was, or was reclaimed);
  // DATA_LOSS for a corrupt record.
  virtual absl::StatusOr<core::PreprocessedFrame> Get(const FrameKey& key) const = 0;

  // Get, with the frame's index entry as List gives it (received_ns and
  // stored_bytes set): what a replica learns of a frame another writer
  // stored (WatchChanges). Errors as Get's. This default reads the frame
  // and lists the store to find its entry; a store with other writers
  // reads both at once.
  virtual absl::StatusOr<StoredFrame> GetStored(const FrameKey& key) const;

  // The metadata of every stored frame (no pixels read), newest acquisition
  // first (ties: larger frame_id first), stored_bytes set.
  virtual absl::StatusOr<std::vector<FrameInfo>> List() const = 0;

  // List, of the frames whose valid points' world-frame x-y bounding box
  // (FrameInfo::points_min_world_m, points_max_world_m) shares a point with
  // `region_world`, a simple world-frame x-y polygon: the subimage query's
  // candidates. PostgreSQL answers it with an ST_Intersects on the
  // footprint's GiST index; this default filters List.
  virtual absl::StatusOr<std::vector<FrameInfo>> ListOver(const core::Polygon2& region_world) const;

  virtual StoreUsage Usage() const = 0;

  // OK while a Put can be written; after a failed write, the failure
  // (RESOURCE_EXHAUSTED, UNAVAILABLE) until the store has recovered. Each
  // call tries to recover (RocksDB: DB::Resume, which succeeds once space
  // is back, or reopening the database once its directory takes writes
  // again), so polling it brings the store back promptly, in-process.
  // Cheap when healthy (no I/O). A store whose writes cannot fail keeps
  // this default.
  virtual absl::Status CheckWritable() { return absl::OkStatus(); }

  // Calls `listener`, on a thread of the store's, with what other writers
  // change from now on (never this store's own Puts); an empty listener
  // stops the calls, waiting for one in progress. A store no one else
  // writes (memory, RocksDB: one process) keeps this default, which never
  // calls it.
  virtual void WatchChanges(StoreChangeListener /*listener*/) {}
};

// How OpenFrameStore sets a store up.
struct FrameStoreOptions {
  RetentionPolicy retention;
  // Stamps each frame's receive time; empty: absl::Now().
  ReceiveClock receive_clock;
};

// Opens a store from a flag value: "memory", or "rocksdb:DIR" (created when
// absent). INVALID_ARGUMENT naming `--store` for anything else.
absl::StatusOr<std::unique_ptr<FrameStore>> OpenFrameStore(std::string_view spec,
                                                           const FrameStoreOptions& options = {});

}  // namespace locus::storage

#endif  // LOCUS_STORAGE_FRAME_STORE_H_
