#ifndef LOCUS_STORAGE_FRAME_STORE_H_
#define LOCUS_STORAGE_FRAME_STORE_H_

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "core/preprocessed_frame.h"
#include "storage/frame_info.h"
#include "storage/retention_policy.h"

namespace locus::storage {

// What a Put did.
struct PutResult {
  // True when newly stored, false when its key was already there (the
  // stored frame is left as it was: re-sending is harmless).
  bool newly_stored = false;
  // Bytes of the stored record (when newly stored).
  uint64_t record_bytes = 0;
  // Frames the retention policy reclaimed to make room (oldest first); they
  // are gone from the store: the caller drops what it keeps of them.
  std::vector<FrameKey> evicted;
};

// What a store holds now.
struct StoreUsage {
  uint64_t frames = 0;
  // Record bytes of the stored frames (what retention budgets count).
  uint64_t record_bytes = 0;
};

// Where the Image Queue Manager keeps preprocessed frames. Implementations
// are thread-safe.
class FrameStore {
 public:
  virtual ~FrameStore() = default;

  // Stores a preprocessed frame (as PreprocessFrame made it) durably before
  // returning (the server acks only after this), then reclaims the oldest
  // frames beyond the retention policy. INVALID_ARGUMENT for an inconsistent
  // frame.
  virtual absl::StatusOr<PutResult> Put(const core::PreprocessedFrame& frame) = 0;

  // NOT_FOUND when the key is not stored (never was, or was reclaimed);
  // DATA_LOSS for a corrupt record.
  virtual absl::StatusOr<core::PreprocessedFrame> Get(const FrameKey& key) const = 0;

  // The metadata of every stored frame (no pixels read), newest acquisition
  // first (ties: larger frame_id first), stored_bytes set.
  virtual absl::StatusOr<std::vector<FrameInfo>> List() const = 0;

  virtual StoreUsage Usage() const = 0;
};

// How OpenFrameStore sets a store up.
struct FrameStoreOptions {
  RetentionPolicy retention;
};

// Opens a store from a flag value: "memory", or "rocksdb:DIR" (created when
// absent). INVALID_ARGUMENT naming `--store` for anything else.
absl::StatusOr<std::unique_ptr<FrameStore>> OpenFrameStore(std::string_view spec,
                                                           const FrameStoreOptions& options = {});

}  // namespace locus::storage

#endif  // LOCUS_STORAGE_FRAME_STORE_H_
