#ifndef LOCUS_SERVER_FRAME_CACHE_H_
#define LOCUS_SERVER_FRAME_CACHE_H_

#include <cstddef>
#include <cstdint>
#include <list>
#include <map>
#include <memory>
#include <string>
#include <utility>

#include "core/preprocessed_frame.h"
#include "storage/frame_info.h"

namespace locus::server {

// What the Image Queue Manager keeps of a frame it has stored: what maps
// and subimage queries read (ranges, edges, interpolable quads, the range
// pyramid, the tags), each plane in a buffer of the shared core::PlanePool,
// so that the cache's frames recycle one another's buffers as they come and
// go. The raw counts, reflectance and rejection reasons, which only the
// store's record holds on to, are dropped: a third of a decoded frame.
core::PreprocessedFrame CachedFormOf(core::PreprocessedFrame frame);

// Bytes a frame holds in RAM: its images, samples and range pyramid.
std::size_t DecodedFrameBytes(const core::PreprocessedFrame& frame);
// The same for the CachedFormOf a frame of `scanner`, known before its
// pixels are read.
std::size_t DecodedFrameBytes(const core::ScannerModel& scanner);

// What the decoded-frame cache holds.
struct FrameCacheUsage {
  std::size_t frames = 0;
  std::size_t bytes = 0;
  std::size_t budget_bytes = 0;
  uint64_t hits = 0;    // lookups served from the cache
  uint64_t misses = 0;  // lookups read from the store
};

// The decoded frames the Image Queue Manager keeps in RAM: at most
// `budget_bytes` of them (DecodedFrameBytes), the least recently used
// evicted first. Frames are shared: one evicted while a map uses it lives
// on until the map lets go, counted in the map's own budget (MapBudget), so
// decoded frames take at most the cache's budget plus each running map's.
// Not thread-safe: the ImageQueue locks.
class FrameCache {
 public:
  explicit FrameCache(std::size_t budget_bytes) : budget_bytes_(budget_bytes) {}

  // The frame cached under `key` (now the most recently used), or null;
  // counted as a hit or a miss.
  std::shared_ptr<const core::PreprocessedFrame> Find(const storage::FrameKey& key);

  // Caches `frame` as the most recently used, evicting the least recently
  // used until within budget. A frame larger than the whole budget is not
  // cached. Replaces a frame already cached under `key`.
  void Insert(const storage::FrameKey& key, std::shared_ptr<const core::PreprocessedFrame> frame);

  void Erase(const storage::FrameKey& key);

  std::size_t bytes() const { return bytes_; }
  std::size_t size() const { return entries_.size(); }
  std::size_t budget_bytes() const { return budget_bytes_; }
  // Find calls that found their frame, and those that did not.
  uint64_t hits() const { return hits_; }
  uint64_t misses() const { return misses_; }
  FrameCacheUsage usage() const { return {size(), bytes(), budget_bytes(), hits_, misses_}; }

 private:
  using Id = std::pair<std::string, uint64_t>;
  struct Entry {
    std::shared_ptr<const core::PreprocessedFrame> frame;
    std::size_t bytes = 0;
    std::list<Id>::iterator recency;
  };
  static Id IdOf(const storage::FrameKey& key) { return {key.source_id, key.frame_id}; }

  const std::size_t budget_bytes_;
  std::size_t bytes_ = 0;
  uint64_t hits_ = 0;
  uint64_t misses_ = 0;
  std::list<Id> recency_;  // most recently used first
  std::map<Id, Entry> entries_;
};

}  // namespace locus::server

#endif  // LOCUS_SERVER_FRAME_CACHE_H_
