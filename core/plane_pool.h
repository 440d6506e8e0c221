#ifndef LOCUS_CORE_PLANE_POOL_H_
#define LOCUS_CORE_PLANE_POOL_H_

#include <cstddef>
#include <cstdint>
#include <mutex>
#include <unordered_map>
#include <vector>

#include "opencv2/core.hpp"

namespace locus::core {

// What a PlanePool holds and has done.
struct PlanePoolUsage {
  std::size_t idle_bytes = 0;    // released buffers kept for reuse
  std::size_t in_use_bytes = 0;  // buffers some cv::Mat still holds
  uint64_t reused = 0;           // allocations served from an idle buffer
  uint64_t mapped = 0;           // allocations that mapped a fresh buffer
};

// A cv::MatAllocator for the image planes of frames that live long and come
// and go all the time: a server's cache of decoded frames evicts one frame
// for each it takes in. Left to malloc, those planes (64-260 KiB each, just
// over glibc's dynamic mmap threshold) are carved from the heap between
// short-lived blocks, and each frame evicted leaves holes that the next
// frame's planes do not fit, so a server's RSS grows with its cache full.
// Here every buffer is its own anonymous mapping, never part of the heap,
// and a released buffer is kept, by exact size, for the next plane of that
// size (every frame of a scanner has the same planes), so a full cache
// recycles its evicted frames' buffers; beyond `max_idle_bytes` of idle
// buffers a released one is unmapped. Thread-safe.
class PlanePool final : public cv::MatAllocator {
 public:
  explicit PlanePool(std::size_t max_idle_bytes);
  ~PlanePool() override;
  PlanePool(const PlanePool&) = delete;
  PlanePool& operator=(const PlanePool&) = delete;

  // The process's pool for frames' planes (32 MiB of idle buffers at most).
  // Never destroyed: a plane may outlive any static.
  static PlanePool& Shared();

  // Whether `mat`'s buffer came from this pool.
  bool Holds(const cv::Mat& mat) const { return mat.u != nullptr && mat.u->currAllocator == this; }

  PlanePoolUsage usage() const;

  // cv::MatAllocator.
  cv::UMatData* allocate(int dims, const int* sizes, int type, void* data, size_t* step,
                         cv::AccessFlag flags, cv::UMatUsageFlags usage_flags) const override;
  bool allocate(cv::UMatData* data, cv::AccessFlag access_flags,
                cv::UMatUsageFlags usage_flags) const override;
  void deallocate(cv::UMatData* data) const override;

 private:
  void* TakeBuffer(std::size_t bytes) const;
  void GiveBack(void* buffer, std::size_t bytes) const;

  const std::size_t max_idle_bytes_;
  mutable std::mutex mutex_;
  mutable std::unordered_map<std::size_t, std::vector<void*>> idle_;  // by size in bytes
  mutable PlanePoolUsage usage_;
};

// A rows x cols matrix whose buffer comes from `allocator` (OpenCV's default
// when null) and returns to it when the last cv::Mat sharing it is gone.
template <typename T>
cv::Mat_<T> AllocateMat(int rows, int cols, cv::MatAllocator* allocator) {
  cv::Mat_<T> mat;
  mat.allocator = allocator;
  mat.create(rows, cols);
  return mat;
}

}  // namespace locus::core

#endif  // LOCUS_CORE_PLANE_POOL_H_
