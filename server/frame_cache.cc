#include "server/frame_cache.h"

namespace locus::server {

std::size_t DecodedFrameBytes(const core::PreprocessedFrame& frame) {
  const auto mat_bytes = [](const cv::Mat& mat) { return mat.total() * mat.elemSize(); };
  const std::size_t quad_bytes = mat_bytes(frame.quad_ok);
  // The pyramid's levels: a float per quad at level 0, a quarter as many at
  // each level above: under 4/3 of a float per quad.
  const std::size_t pyramid_bytes = quad_bytes * sizeof(float) * 4 / 3;
  return sizeof(core::PreprocessedFrame) + mat_bytes(frame.range_m) + quad_bytes +
         mat_bytes(frame.edges) + mat_bytes(frame.invalid_reason) + pyramid_bytes +
         frame.frame.range_counts.size() * sizeof(uint16_t) +
         frame.frame.reflectance.size() * sizeof(uint16_t);
}

std::size_t DecodedFrameBytes(const core::ScannerModel& scanner) {
  const std::size_t pixels = static_cast<std::size_t>(scanner.rows) * scanner.cols;
  const std::size_t quads = static_cast<std::size_t>(scanner.rows - 1) * (scanner.cols - 1);
  // Per pixel: range (float), edges, invalid reason, counts and reflectance
  // (uint16 each); per quad: its flag and the pyramid's floats.
  return sizeof(core::PreprocessedFrame) + pixels * (sizeof(float) + 2 + 2 * sizeof(uint16_t)) +
         quads + quads * sizeof(float) * 4 / 3;
}

std::shared_ptr<const core::PreprocessedFrame> FrameCache::Find(const storage::FrameKey& key) {
  const auto it = entries_.find(IdOf(key));
  if (it == entries_.end()) {
    ++misses_;
    return nullptr;
  }
  ++hits_;
  recency_.splice(recency_.begin(), recency_, it->second.recency);
  return it->second.frame;
}

void FrameCache::Insert(const storage::FrameKey& key,
                        std::shared_ptr<const core::PreprocessedFrame> frame) {
  Erase(key);
  const std::size_t bytes = DecodedFrameBytes(*frame);
  if (bytes > budget_bytes_) return;
  while (bytes_ + bytes > budget_bytes_) {
    const auto oldest = entries_.find(recency_.back());
    bytes_ -= oldest->second.bytes;
    entries_.erase(oldest);
    recency_.pop_back();
  }
  recency_.push_front(IdOf(key));
  entries_.emplace(IdOf(key), Entry{std::move(frame), bytes, recency_.begin()});
  bytes_ += bytes;
}

void FrameCache::Erase(const storage::FrameKey& key) {
  const auto it = entries_.find(IdOf(key));
  if (it == entries_.end()) return;
  bytes_ -= it->second.bytes;
  recency_.erase(it->second.recency);
  entries_.erase(it);
}

}  // namespace locus::server
