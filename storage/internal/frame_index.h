#ifndef LOCUS_STORAGE_INTERNAL_FRAME_INDEX_H_
#define LOCUS_STORAGE_INTERNAL_FRAME_INDEX_H_

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "storage/frame_info.h"

namespace locus::storage::internal {

// What the index keeps of a stored frame.
struct IndexedFrame {
  FrameKey key;
  int64_t acquired_ns = 0;
  uint64_t record_bytes = 0;
  int64_t received_ns = 0;
};

// The in-memory index of stored frames, ordered newest acquisition first
// (ties: larger frame_id first, then source_id ascending) and by receive
// time, with their totals. Not thread-safe: its owner locks.
class FrameIndex {
 public:
  bool Contains(const FrameKey& key) const { return by_key_.contains(Id(key)); }

  // The frame stored under `key`, if any.
  std::optional<IndexedFrame> Find(const FrameKey& key) const {
    const auto it = by_key_.find(Id(key));
    if (it == by_key_.end()) return std::nullopt;
    return it->second;
  }

  // Adds a frame; false (and no change) when its key is already there.
  bool Insert(const IndexedFrame& frame) {
    const auto [it, inserted] = by_key_.emplace(Id(frame.key), frame);
    if (inserted) {
      by_time_.insert(frame);
      by_received_.emplace(frame.received_ns, Id(frame.key));
      record_bytes_ += frame.record_bytes;
    }
    return inserted;
  }

  void Erase(const FrameKey& key) {
    const auto it = by_key_.find(Id(key));
    if (it == by_key_.end()) return;
    by_time_.erase(it->second);
    by_received_.erase({it->second.received_ns, it->first});
    record_bytes_ -= it->second.record_bytes;
    by_key_.erase(it);
  }

  // Oldest first, ending at (excluding) the first frame acquired at or
  // after `end_ns`.
  std::vector<FrameKey> OldestBefore(int64_t end_ns) const {
    std::vector<FrameKey> keys;
    for (auto it = by_time_.rbegin(); it != by_time_.rend() && it->acquired_ns < end_ns; ++it) {
      keys.push_back(it->key);
    }
    return keys;
  }

  // Acquired in [begin_ns, end_ns), oldest first.
  std::vector<FrameKey> AcquiredIn(int64_t begin_ns, int64_t end_ns) const {
    std::vector<FrameKey> keys;
    for (auto it = by_time_.rbegin(); it != by_time_.rend() && it->acquired_ns < end_ns; ++it) {
      if (it->acquired_ns >= begin_ns) keys.push_back(it->key);
    }
    return keys;
  }

  // The frame received first (ties: the smaller key), and the last receive
  // time.
  std::optional<IndexedFrame> OldestReceived() const {
    if (by_received_.empty()) return std::nullopt;
    return by_key_.at(by_received_.begin()->second);
  }
  std::optional<int64_t> NewestReceivedNs() const {
    if (by_received_.empty()) return std::nullopt;
    return by_received_.rbegin()->first;
  }

  std::optional<IndexedFrame> Oldest() const {
    if (by_time_.empty()) return std::nullopt;
    return *by_time_.rbegin();
  }
  std::optional<int64_t> NewestAcquiredNs() const {
    if (by_time_.empty()) return std::nullopt;
    return by_time_.begin()->acquired_ns;
  }

  std::vector<IndexedFrame> NewestFirst() const {
    return std::vector<IndexedFrame>(by_time_.begin(), by_time_.end());
  }

  std::size_t size() const { return by_key_.size(); }
  bool empty() const { return by_key_.empty(); }
  uint64_t record_bytes() const { return record_bytes_; }

 private:
  struct NewestFirstOrder {
    bool operator()(const IndexedFrame& a, const IndexedFrame& b) const {
      if (a.acquired_ns != b.acquired_ns) return a.acquired_ns > b.acquired_ns;
      if (a.key.frame_id != b.key.frame_id) return a.key.frame_id > b.key.frame_id;
      return a.key.source_id < b.key.source_id;
    }
  };
  static std::pair<std::string, uint64_t> Id(const FrameKey& key) {
    return {key.source_id, key.frame_id};
  }

  std::map<std::pair<std::string, uint64_t>, IndexedFrame> by_key_;
  std::set<IndexedFrame, NewestFirstOrder> by_time_;
  std::set<std::pair<int64_t, std::pair<std::string, uint64_t>>> by_received_;
  uint64_t record_bytes_ = 0;
};

// Newest acquisition first, ties by larger frame_id then source_id
// ascending (FrameStore::List's order).
inline bool NewerThan(const FrameInfo& a, const FrameInfo& b) {
  if (a.acquired_ns != b.acquired_ns) return a.acquired_ns > b.acquired_ns;
  if (a.key.frame_id != b.key.frame_id) return a.key.frame_id > b.key.frame_id;
  return a.key.source_id < b.key.source_id;
}

}  // namespace locus::storage::internal

#endif  // LOCUS_STORAGE_INTERNAL_FRAME_INDEX_H_
