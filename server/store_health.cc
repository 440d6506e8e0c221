#include "server/store_health.h"

#include <utility>

namespace locus::server {

StoreHealthWatcher::StoreHealthWatcher(Check check, OnChange on_change, absl::Duration interval)
    : check_(std::move(check)), on_change_(std::move(on_change)), interval_(interval) {
  thread_ = std::thread([this] { Run(); });
}

void StoreHealthWatcher::Stop() {
  {
    absl::MutexLock lock(&mutex_);
    stopping_ = true;
  }
  if (thread_.joinable()) thread_.join();
}

void StoreHealthWatcher::Run() {
  bool writable = true;
  absl::MutexLock lock(&mutex_);
  while (!mutex_.AwaitWithTimeout(absl::Condition(&stopping_), interval_)) {
    mutex_.Unlock();
    const absl::Status status = check_();
    if (status.ok() != writable) {
      writable = status.ok();
      on_change_(status);
    }
    mutex_.Lock();
  }
}

}  // namespace locus::server
