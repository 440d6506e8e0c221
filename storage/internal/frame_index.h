#ifndef LOCUS_STORAGE_INTERNAL_FRAME_INDEX_H_
#define LOCUS_STORAGE_INTERNAL_FRAME_INDEX_H_

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "storage/frame_store.h"

namespace locus::storage::internal {

// The in-memory index of stored frames, ordered newest acquisition first
// (ties: larger frame_id first, then source_id ascending). Not thread-safe:
// its owner locks.
class FrameIndex {
 public:
  bool Contains(const FrameKey& key) const {
    return by_key_.contains(std::make_pair(key.source_id, key.frame_id));
  }

  // Adds a frame; false (and no change) when its key is already there.
  bool Insert(const FrameSummary& summary) {
    const auto [it, inserted] = by_key_.emplace(
        std::make_pair(summary.key.source_id, summary.key.frame_id), summary.acquired_ns);
    if (inserted) by_time_.insert(summary);
    return inserted;
  }

  std::vector<FrameSummary> NewestFirst() const {
    return std::vector<FrameSummary>(by_time_.begin(), by_time_.end());
  }

  std::size_t size() const { return by_key_.size(); }

 private:
  struct NewestFirstOrder {
    bool operator()(const FrameSummary& a, const FrameSummary& b) const {
      if (a.acquired_ns != b.acquired_ns) return a.acquired_ns > b.acquired_ns;
      if (a.key.frame_id != b.key.frame_id) return a.key.frame_id > b.key.frame_id;
      return a.key.source_id < b.key.source_id;
    }
  };

  std::map<std::pair<std::string, uint64_t>, int64_t> by_key_;
  std::set<FrameSummary, NewestFirstOrder> by_time_;
};

}  // namespace locus::storage::internal

#endif  // LOCUS_STORAGE_INTERNAL_FRAME_INDEX_H_
