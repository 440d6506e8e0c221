#include "server/worker_pool.h"

#include <pthread.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <utility>

#include "absl/strings/str_cat.h"
#include "program/logging.h"

namespace locus::server {

int ResolveWorkerThreads(int requested) {
  if (requested > 0) return requested;
  const int hardware = static_cast<int>(std::thread::hardware_concurrency());
  return std::max(2, hardware);
}

namespace {

// Names the calling thread "locus-<pool>-<i>" (Linux keeps 15 characters).
void NameThisThread(const std::string& pool, int index) {
  const std::string name = absl::StrCat("locus-", pool, "-", index).substr(0, 15);
  pthread_setname_np(pthread_self(), name.c_str());
}

// Lowers the calling thread's priority by `nice` from what it started with
// (per thread on Linux: PRIO_PROCESS with a thread id), at most to 19: a
// server started under `nice -n 5` runs its map threads below its ingest
// threads all the same. A failure leaves the thread as it was, logged: the
// pool still works, only without the lower priority.
void LowerThisThreadsPriority(const std::string& pool, int nice) {
  if (nice <= 0) return;
  const id_t tid = static_cast<id_t>(syscall(SYS_gettid));
  errno = 0;
  const int current = getpriority(PRIO_PROCESS, tid);
  if (errno != 0) return;
  if (setpriority(PRIO_PROCESS, tid, std::min(current + nice, kMaxWorkerNice)) != 0) {
    program::Log(program::LogLevel::kWarning, "worker_nice_failed",
                 {{"pool", pool}, {"nice", nice}, {"reason", std::strerror(errno)}});
  }
}

}  // namespace

WorkerPool::WorkerPool(std::string name, int threads, int queue_capacity, int nice)
    : name_(std::move(name)),
      queue_capacity_(std::max(1, queue_capacity)),
      nice_(std::clamp(nice, 0, kMaxWorkerNice)) {
  const int count = std::max(1, threads);
  threads_.reserve(count);
  for (int i = 0; i < count; ++i) threads_.emplace_back([this, i] { Run(i); });
}

WorkerPool::~WorkerPool() { Shutdown(); }

bool WorkerPool::TrySubmit(std::function<void()> task) {
  absl::MutexLock lock(&mutex_);
  if (stopping_ || static_cast<int>(queue_.size()) >= queue_capacity_) {
    ++refused_;
    return false;
  }
  queue_.push_back(std::move(task));
  return true;
}

void WorkerPool::Shutdown() {
  absl::MutexLock join_lock(&join_mutex_);
  {
    absl::MutexLock lock(&mutex_);
    stopping_ = true;
  }
  for (std::thread& thread : threads_) {
    if (thread.joinable()) thread.join();
  }
}

int WorkerPool::queued() const {
  absl::MutexLock lock(&mutex_);
  return static_cast<int>(queue_.size());
}

int WorkerPool::running() const {
  absl::MutexLock lock(&mutex_);
  return running_;
}

bool WorkerPool::ReadyLocked() const { return stopping_ || !queue_.empty(); }

void WorkerPool::Run(int index) {
  NameThisThread(name_, index);
  LowerThisThreadsPriority(name_, nice_);
  while (true) {
    std::function<void()> task;
    {
      absl::MutexLock lock(&mutex_);
      mutex_.Await(absl::Condition(this, &WorkerPool::ReadyLocked));
      // Drain: a stopping pool still runs what was accepted.
      if (queue_.empty()) return;
      task = std::move(queue_.front());
      queue_.pop_front();
      ++running_;
    }
    task();
    absl::MutexLock lock(&mutex_);
    --running_;
  }
}

}  // namespace locus::server
