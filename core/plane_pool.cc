#include "core/plane_pool.h"

#include <sys/mman.h>

#include <new>

namespace locus::core {

PlanePool::PlanePool(std::size_t max_idle_bytes) : max_idle_bytes_(max_idle_bytes) {}

PlanePool::~PlanePool() {
  for (auto& [bytes, buffers] : idle_) {
    for (void* buffer : buffers) munmap(buffer, bytes);
  }
}

PlanePool& PlanePool::Shared() {
  static PlanePool* const pool = new PlanePool(std::size_t{32} << 20);
  return *pool;
}

PlanePoolUsage PlanePool::usage() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return usage_;
}

void* PlanePool::TakeBuffer(std::size_t bytes) const {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    usage_.in_use_bytes += bytes;
    const auto found = idle_.find(bytes);
    if (found != idle_.end() && !found->second.empty()) {
      void* buffer = found->second.back();
      found->second.pop_back();
      usage_.idle_bytes -= bytes;
      ++usage_.reused;
      return buffer;
    }
    ++usage_.mapped;
  }
  void* buffer = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (buffer == MAP_FAILED) {
    std::lock_guard<std::mutex> lock(mutex_);
    usage_.in_use_bytes -= bytes;
    throw std::bad_alloc();  // as malloc's failure does inside OpenCV
  }
  return buffer;
}

void PlanePool::GiveBack(void* buffer, std::size_t bytes) const {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    usage_.in_use_bytes -= bytes;
    if (usage_.idle_bytes + bytes <= max_idle_bytes_) {
      idle_[bytes].push_back(buffer);
      usage_.idle_bytes += bytes;
      return;
    }
  }
  munmap(buffer, bytes);
}

cv::UMatData* PlanePool::allocate(int dims, const int* sizes, int type, void* data, size_t* step,
                                  cv::AccessFlag /*flags*/,
                                  cv::UMatUsageFlags /*usage_flags*/) const {
  // As OpenCV's own allocator: a dense layout unless the caller gave the
  // data and its steps.
  std::size_t total = CV_ELEM_SIZE(type);
  for (int i = dims - 1; i >= 0; --i) {
    if (step != nullptr) {
      if (data != nullptr && step[i] != cv::Mat::AUTO_STEP) {
        total = step[i];
      } else {
        step[i] = total;
      }
    }
    total *= static_cast<std::size_t>(sizes[i]);
  }
  auto* u = new cv::UMatData(this);
  u->size = total;
  if (data != nullptr) {
    u->data = u->origdata = static_cast<uchar*>(data);
    u->flags |= cv::UMatData::USER_ALLOCATED;
  } else if (total > 0) {  // (cv::Mat::create asks nothing of an empty matrix)
    u->data = u->origdata = static_cast<uchar*>(TakeBuffer(total));
  }
  return u;
}

bool PlanePool::allocate(cv::UMatData* data, cv::AccessFlag /*access_flags*/,
                         cv::UMatUsageFlags /*usage_flags*/) const {
  return data != nullptr;
}

void PlanePool::deallocate(cv::UMatData* data) const {
  if (data == nullptr) return;
  if (!(data->flags & cv::UMatData::USER_ALLOCATED) && data->origdata != nullptr) {
    GiveBack(data->origdata, data->size);
    data->origdata = nullptr;
  }
  delete data;
}

}  // namespace locus::core
