#include "server/frame_cache.h"

#include "core/plane_pool.h"
#include "core/range_pyramid.h"

namespace locus::server {

std::size_t DecodedFrameBytes(const core::PreprocessedFrame& frame) {
  const auto mat_bytes = [](const cv::Mat& mat) { return mat.total() * mat.elemSize(); };
  const std::size_t quad_bytes = mat_bytes(frame.quad_ok);
  const std::size_t pyramid_bytes =
      core::RangePyramid::LevelBytesFor(frame.quad_ok.rows, frame.quad_ok.cols);
  return sizeof(core::PreprocessedFrame) + mat_bytes(frame.range_m) + quad_bytes +
         mat_bytes(frame.edges) + mat_bytes(frame.invalid_reason) + pyramid_bytes +
         frame.frame.range_counts.size() * sizeof(uint16_t) +
         frame.frame.reflectance.size() * sizeof(uint16_t);
}

std::size_t DecodedFrameBytes(const core::ScannerModel& scanner) {
  const std::size_t pixels = static_cast<std::size_t>(scanner.rows) * scanner.cols;
  const std::size_t quads = static_cast<std::size_t>(scanner.rows - 1) * (scanner.cols - 1);
  // Per pixel: range (float) and edges; per quad: its flag; and the
  // pyramid's levels.
  return sizeof(core::PreprocessedFrame) + pixels * (sizeof(float) + 1) + quads +
         core::RangePyramid::LevelBytesFor(scanner.rows - 1, scanner.cols - 1);
}

namespace {

// `plane` itself when its buffer is the pool's already, else a copy in one.
template <typename T>
cv::Mat_<T> InPool(const cv::Mat_<T>& plane, core::PlanePool& pool) {
  if (plane.empty() || pool.Holds(plane)) return plane;
  cv::Mat_<T> copy = core::AllocateMat<T>(plane.rows, plane.cols, &pool);
  plane.copyTo(copy);
  return copy;
}

}  // namespace

core::PreprocessedFrame CachedFormOf(core::PreprocessedFrame frame) {
  core::PlanePool& pool = core::PlanePool::Shared();
  // (Assigning {} would keep their capacity.)
  std::vector<uint16_t>().swap(frame.frame.range_counts);
  std::vector<uint16_t>().swap(frame.frame.reflectance);
  frame.invalid_reason.release();
  // A frame decoded from a record is in the pool already; one just
  // preprocessed is not, and its pyramid is rebuilt there from the copies.
  if (!pool.Holds(frame.range_m) || !pool.Holds(frame.quad_ok)) {
    frame.range_m = InPool(frame.range_m, pool);
    frame.quad_ok = InPool(frame.quad_ok, pool);
    frame.range_pyramid = core::RangePyramid(frame.range_m, frame.quad_ok, &pool);
  }
  frame.edges = InPool(frame.edges, pool);
  return frame;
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
