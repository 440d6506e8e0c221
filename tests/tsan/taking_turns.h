#ifndef LOCUS_TESTS_TSAN_TAKING_TURNS_H_
#define LOCUS_TESTS_TSAN_TAKING_TURNS_H_

// Two threads meet, then run their step one after the other: the second
// waits until the first has run. Both waits spin on relaxed atomics, which
// order nothing for TSan, so the two steps stay unordered by anything else
// (the deliberate races of frame_tally_race.cc and reactor_race.cc). Not at
// the same instant: TSan checks and updates a word's shadow without a lock,
// so two writes that land together can each miss the other (CI missed a
// race that way, twice, on two idle cores). One after the other, the second
// write always finds the first in the shadow.

#include <atomic>

namespace locus::tsan {

class TakingTurns {
 public:
  // Called once by each of the two threads.
  template <typename Step>
  void Take(Step&& step) {
    const int order = met_.fetch_add(1, std::memory_order_relaxed);
    while (met_.load(std::memory_order_relaxed) < 2) {
    }
    if (order > 0) {
      while (!first_done_.load(std::memory_order_relaxed)) {
      }
    }
    step();
    if (order == 0) first_done_.store(true, std::memory_order_relaxed);
  }

 private:
  std::atomic<int> met_{0};
  std::atomic<bool> first_done_{false};
};

}  // namespace locus::tsan

#endif  // LOCUS_TESTS_TSAN_TAKING_TURNS_H_
