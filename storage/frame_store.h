#ifndef LOCUS_STORAGE_FRAME_STORE_H_
#define LOCUS_STORAGE_FRAME_STORE_H_

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "core/range_frame.h"
#include "storage/frame_info.h"

namespace locus::storage {

struct FrameSummary {
  FrameKey key;
  int64_t acquired_ns = 0;
};

// Where the Image Queue Manager keeps frames. Implementations are
// thread-safe.
class FrameStore {
 public:
  virtual ~FrameStore() = default;

  // Stores a frame durably before returning (the server acks only after
  // this). Returns true when newly stored, false when its key was already
  // there (the stored frame is left as it was: re-sending is harmless).
  virtual absl::StatusOr<bool> Put(const core::RangeFrame& frame) = 0;

  // NOT_FOUND when the key is not stored; DATA_LOSS for a corrupt record.
  virtual absl::StatusOr<core::RangeFrame> Get(const FrameKey& key) const = 0;

  // Every stored frame, newest acquisition first (ties: larger frame_id
  // first).
  virtual absl::StatusOr<std::vector<FrameSummary>> List() const = 0;
};

// Opens a store from a flag value: "memory", or "rocksdb:DIR" (created when
// absent). INVALID_ARGUMENT naming `--store` for anything else.
absl::StatusOr<std::unique_ptr<FrameStore>> OpenFrameStore(std::string_view spec);

}  // namespace locus::storage

#endif  // LOCUS_STORAGE_FRAME_STORE_H_
