#ifndef LOCUS_PROGRAM_PHASE_LOG_H_
#define LOCUS_PROGRAM_PHASE_LOG_H_

#include <string>
#include <thread>

#include "absl/synchronization/notification.h"
#include "absl/time/time.h"

namespace locus::program {

// Logs a slow step of a program's start (opening a large store, listing its
// frames) so that an operator sees it is under way: "phase_started" at
// once, "phase_progress" with the seconds so far every `interval` while it
// lasts, and "phase_done" with its duration when destroyed.
//
//   { PhaseLog phase("store_open"); store = Open(...); }
class PhaseLog {
 public:
  explicit PhaseLog(std::string phase, absl::Duration interval = absl::Seconds(5));
  ~PhaseLog();
  PhaseLog(const PhaseLog&) = delete;
  PhaseLog& operator=(const PhaseLog&) = delete;

 private:
  const std::string phase_;
  const absl::Time start_;
  absl::Notification done_;
  std::thread ticker_;
};

}  // namespace locus::program

#endif  // LOCUS_PROGRAM_PHASE_LOG_H_
