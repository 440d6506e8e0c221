#include "storage/memory_frame_store.h"

#include <algorithm>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/status_macros.h"
#include "storage/internal/frame_index.h"
#include "storage/internal/record_format.h"
#include "storage/internal/same_frame.h"

namespace locus::storage {
namespace {

using internal::KeyForMessage;

class MemoryFrameStore final : public FrameStore {
 public:
  MemoryFrameStore(const RetentionPolicy& retention, ReceiveClock clock)
      : retention_(retention), clock_(std::move(clock)) {}

  absl::StatusOr<PutResult> Put(const core::PreprocessedFrame& frame) override {
    LOCUS_RETURN_IF_ERROR(internal::ValidateForStorage(frame));
    // Records, as on disk: every Get decodes and checks one.
    const int64_t received_ns = ReceivedNow(clock_);
    std::string record = internal::EncodeFrameRecord(frame, received_ns);
    FrameInfo info = InfoOf(frame);
    info.received_ns = received_ns;
    info.stored_bytes = record.size();
    std::unique_lock<std::mutex> lock(mu_);
    if (const auto stored = frames_.find(Id(info.key)); stored != frames_.end()) {
      const std::string stored_record = stored->second.record;
      lock.unlock();
      LOCUS_ASSIGN_OR_RETURN(core::PreprocessedFrame stored_frame,
                             internal::DecodeFrameRecord(stored_record, info.key));
      LOCUS_RETURN_IF_ERROR(internal::CheckSameFrame(stored_frame.frame, frame.frame));
      return PutResult{};
    }
    if (ReclaimedAtOnceLocked(info)) {
      return ReclaimedAtOnceError(KeyForMessage(info.key), info.acquired_ns);
    }
    PutResult result;
    result.newly_stored =
        index_.Insert({info.key, info.acquired_ns, info.stored_bytes, info.received_ns});
    result.record_bytes = info.stored_bytes;
    result.received_ns = info.received_ns;
    auto id = Id(info.key);
    frames_.emplace(std::move(id), Entry{std::move(record), std::move(info)});
    EvictLocked(&result.evicted);
    return result;
  }

  absl::StatusOr<core::PreprocessedFrame> Get(const FrameKey& key) const override {
    std::string record;
    {
      std::lock_guard<std::mutex> lock(mu_);
      const auto it = frames_.find(Id(key));
      if (it == frames_.end()) {
        return absl::NotFoundError(absl::StrCat("frame ", KeyForMessage(key), " is not stored"));
      }
      record = it->second.record;
    }
    return internal::DecodeFrameRecord(record, key);
  }

  absl::StatusOr<std::vector<FrameInfo>> List() const override {
    std::lock_guard<std::mutex> lock(mu_);
    std::vector<FrameInfo> infos;
    infos.reserve(frames_.size());
    for (const internal::IndexedFrame& frame : index_.NewestFirst()) {
      infos.push_back(frames_.at(Id(frame.key)).info);
    }
    return infos;
  }

  StoreUsage Usage() const override {
    std::lock_guard<std::mutex> lock(mu_);
    return {index_.size(), index_.record_bytes()};
  }

 private:
  struct Entry {
    std::string record;
    FrameInfo info;
  };
  static std::pair<std::string, uint64_t> Id(const FrameKey& key) {
    return {key.source_id, key.frame_id};
  }

  // True for a frame older than every stored one that would lie outside
  // retention as soon as it were stored (received now, it is never outside
  // the age limit).
  bool ReclaimedAtOnceLocked(const FrameInfo& info) const {
    const std::optional<internal::IndexedFrame> oldest = index_.Oldest();
    if (!oldest.has_value()) return false;
    const bool older_than_all =
        info.acquired_ns < oldest->acquired_ns ||
        (info.acquired_ns == oldest->acquired_ns && info.key.frame_id < oldest->key.frame_id);
    return older_than_all && OutsideSizeRetention(retention_, index_.size(), index_.record_bytes());
  }

  // Reclaims, one by one, the frames received longer ago than the age limit
  // and the oldest acquired while they lie outside the size limits.
  void EvictLocked(std::vector<FrameKey>* evicted) {
    const auto reclaim = [&](const internal::IndexedFrame& frame) {
      index_.Erase(frame.key);
      frames_.erase(Id(frame.key));
      evicted->push_back(frame.key);
    };
    while (index_.size() > 1) {
      const internal::IndexedFrame first = *index_.OldestReceived();
      if (!OutsideAgeRetention(retention_, first.received_ns, *index_.NewestReceivedNs())) break;
      reclaim(first);
    }
    while (index_.size() > 1) {
      const internal::IndexedFrame oldest = *index_.Oldest();
      if (!OutsideSizeRetention(retention_, index_.size() - 1,
                                index_.record_bytes() - oldest.record_bytes)) {
        return;
      }
      reclaim(oldest);
    }
  }

  const RetentionPolicy retention_;
  const ReceiveClock clock_;
  mutable std::mutex mu_;
  internal::FrameIndex index_;
  std::map<std::pair<std::string, uint64_t>, Entry> frames_;
};

}  // namespace

std::unique_ptr<FrameStore> NewMemoryFrameStore(const RetentionPolicy& retention,
                                                ReceiveClock clock) {
  return std::make_unique<MemoryFrameStore>(retention, std::move(clock));
}

}  // namespace locus::storage
