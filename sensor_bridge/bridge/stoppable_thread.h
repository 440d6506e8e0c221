#ifndef LOCUS_SENSOR_BRIDGE_BRIDGE_STOPPABLE_THREAD_H_
#define LOCUS_SENSOR_BRIDGE_BRIDGE_STOPPABLE_THREAD_H_

// A thread that paces itself (a period, a rate, a display) and must stop at
// once when asked, not after its current sleep.

#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

#include "absl/time/time.h"

namespace locus::bridge {

class StoppableThread {
 public:
  // What the thread's body sleeps through.
  class Sleeper {
   public:
    // Sleeps until `deadline` or Stop(), whichever is first: true once the
    // thread is to stop.
    bool SleepUntil(absl::Time deadline);
    bool SleepFor(absl::Duration duration);

   private:
    friend class StoppableThread;
    explicit Sleeper(StoppableThread& thread) : thread_(thread) {}
    StoppableThread& thread_;
  };

  // Runs `body` on a new thread; it should return once a Sleeper call says
  // to stop.
  explicit StoppableThread(std::function<void(Sleeper&)> body);
  ~StoppableThread();  // Stop()
  StoppableThread(const StoppableThread&) = delete;
  StoppableThread& operator=(const StoppableThread&) = delete;

  // Wakes the body and waits for it to return. Idempotent.
  void Stop();

 private:
  std::mutex mutex_;
  std::condition_variable stop_;
  bool stopping_ = false;  // guarded by mutex_
  std::thread thread_;
};

}  // namespace locus::bridge

#endif  // LOCUS_SENSOR_BRIDGE_BRIDGE_STOPPABLE_THREAD_H_
