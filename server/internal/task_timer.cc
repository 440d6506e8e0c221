#include "server/internal/task_timer.h"

#include <utility>

namespace locus::server::internal {

TaskTimer::TaskTimer() : thread_([this] { Loop(); }) {}

TaskTimer::~TaskTimer() {
  {
    absl::MutexLock lock(&mutex_);
    stopping_ = true;
  }
  thread_.join();
}

TaskTimer::TaskId TaskTimer::RunAt(absl::Time when, std::function<void()> task) {
  absl::MutexLock lock(&mutex_);
  const TaskId id = next_id_++;
  tasks_.emplace(id, Task{when, std::move(task)});
  ++changes_;
  return id;
}

bool TaskTimer::Cancel(TaskId id) {
  absl::MutexLock lock(&mutex_);
  if (tasks_.erase(id) == 0) return false;
  ++changes_;
  return true;
}

int TaskTimer::pending() const {
  absl::MutexLock lock(&mutex_);
  return static_cast<int>(tasks_.size());
}

void TaskTimer::Loop() {
  absl::MutexLock lock(&mutex_);
  while (!stopping_) {
    auto earliest = tasks_.end();
    for (auto it = tasks_.begin(); it != tasks_.end(); ++it) {
      if (earliest == tasks_.end() || it->second.when < earliest->second.when) earliest = it;
    }
    const absl::Time now = absl::Now();
    if (earliest != tasks_.end() && earliest->second.when <= now) {
      std::function<void()> run = std::move(earliest->second.run);
      tasks_.erase(earliest);
      // Unlocked, so that a task may schedule or cancel others.
      mutex_.Unlock();
      run();
      mutex_.Lock();
      continue;
    }
    const uint64_t seen = changes_;
    const auto changed = [this, seen]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_) {
      return stopping_ || changes_ != seen;
    };
    const absl::Time deadline =
        earliest == tasks_.end() ? absl::InfiniteFuture() : earliest->second.when;
    mutex_.AwaitWithDeadline(absl::Condition(&changed), deadline);
  }
}

}  // namespace locus::server::internal
