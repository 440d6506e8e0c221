#include "server/internal/work_tracker.h"

namespace locus::server::internal {

bool WorkTracker::TryBegin() {
  absl::MutexLock lock(&mutex_);
  if (draining_) return false;
  ++active_;
  return true;
}

void WorkTracker::End() {
  absl::MutexLock lock(&mutex_);
  --active_;
}

void WorkTracker::StartDraining() {
  absl::MutexLock lock(&mutex_);
  draining_ = true;
}

bool WorkTracker::draining() const {
  absl::MutexLock lock(&mutex_);
  return draining_;
}

bool WorkTracker::AwaitIdle(absl::Duration timeout) {
  absl::MutexLock lock(&mutex_);
  const auto idle = [this]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_) { return active_ == 0; };
  return mutex_.AwaitWithTimeout(absl::Condition(&idle), timeout);
}

int WorkTracker::active() const {
  absl::MutexLock lock(&mutex_);
  return active_;
}

}  // namespace locus::server::internal
