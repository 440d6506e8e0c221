#include "storage/memory_frame_store.h"

#include <map>
#include <mutex>
#include <string>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/status_macros.h"
#include "storage/internal/frame_index.h"
#include "storage/internal/record_format.h"

namespace locus::storage {
namespace {

class MemoryFrameStore final : public FrameStore {
 public:
  absl::StatusOr<bool> Put(const core::RangeFrame& frame) override {
    LOCUS_RETURN_IF_ERROR(core::ValidateRangeFrame(frame));
    std::lock_guard<std::mutex> lock(mu_);
    const FrameSummary summary{{frame.source_id, frame.frame_id}, frame.acquired_ns};
    if (!index_.Insert(summary)) return false;
    frames_.emplace(std::make_pair(frame.source_id, frame.frame_id), frame);
    return true;
  }

  absl::StatusOr<core::RangeFrame> Get(const FrameKey& key) const override {
    std::lock_guard<std::mutex> lock(mu_);
    const auto it = frames_.find(std::make_pair(key.source_id, key.frame_id));
    if (it == frames_.end()) {
      return absl::NotFoundError(
          absl::StrCat("frame ", internal::KeyForMessage(key), " is not stored"));
    }
    return it->second;
  }

  absl::StatusOr<std::vector<FrameSummary>> List() const override {
    std::lock_guard<std::mutex> lock(mu_);
    return index_.NewestFirst();
  }

 private:
  mutable std::mutex mu_;
  internal::FrameIndex index_;
  std::map<std::pair<std::string, uint64_t>, core::RangeFrame> frames_;
};

}  // namespace

std::unique_ptr<FrameStore> NewMemoryFrameStore() { return std::make_unique<MemoryFrameStore>(); }

}  // namespace locus::storage
