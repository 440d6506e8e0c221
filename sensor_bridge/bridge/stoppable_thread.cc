#include "sensor_bridge/bridge/stoppable_thread.h"

#include <utility>

#include "absl/time/clock.h"

namespace locus::bridge {

bool StoppableThread::Sleeper::SleepUntil(absl::Time deadline) {
  std::unique_lock<std::mutex> lock(thread_.mutex_);
  thread_.stop_.wait_until(lock, absl::ToChronoTime(deadline),
                           [this] { return thread_.stopping_; });
  return thread_.stopping_;
}

bool StoppableThread::Sleeper::SleepFor(absl::Duration duration) {
  return SleepUntil(absl::Now() + duration);
}

StoppableThread::StoppableThread(std::function<void(Sleeper&)> body) {
  thread_ = std::thread([this, body = std::move(body)] {
    Sleeper sleeper(*this);
    body(sleeper);
  });
}

StoppableThread::~StoppableThread() { Stop(); }

void StoppableThread::Stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  stop_.notify_all();
  if (thread_.joinable()) thread_.join();
}

}  // namespace locus::bridge
