#include "server/frame_listeners.h"

#include <utility>

namespace locus::server {

FrameListenerRegistry::Handle::Handle(Handle&& other) noexcept
    : registry_(std::exchange(other.registry_, nullptr)), id_(other.id_) {}

FrameListenerRegistry::Handle& FrameListenerRegistry::Handle::operator=(Handle&& other) noexcept {
  if (this != &other) {
    Reset();
    registry_ = std::exchange(other.registry_, nullptr);
    id_ = other.id_;
  }
  return *this;
}

void FrameListenerRegistry::Handle::Reset() {
  if (registry_ != nullptr) std::exchange(registry_, nullptr)->Remove(id_);
}

FrameListenerRegistry::Handle FrameListenerRegistry::Add(Listener listener) {
  absl::MutexLock lock(&mutex_);
  const uint64_t id = next_id_++;
  listeners_.emplace(id, std::move(listener));
  return Handle(this, id);
}

void FrameListenerRegistry::Notify(const core::PreprocessedFrame& frame) {
  absl::MutexLock lock(&mutex_);
  for (const auto& [id, listener] : listeners_) listener(frame);
}

int FrameListenerRegistry::size() const {
  absl::MutexLock lock(&mutex_);
  return static_cast<int>(listeners_.size());
}

void FrameListenerRegistry::Remove(uint64_t id) {
  absl::MutexLock lock(&mutex_);
  listeners_.erase(id);
}

}  // namespace locus::server
