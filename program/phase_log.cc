#include "program/phase_log.h"

#include <utility>

#include "absl/time/clock.h"
#include "program/logging.h"

namespace locus::program {

PhaseLog::PhaseLog(std::string phase, absl::Duration interval)
    : phase_(std::move(phase)), start_(absl::Now()) {
  Log(LogLevel::kInfo, "phase_started", {{"phase", phase_}});
  ticker_ = std::thread([this, interval] {
    while (!done_.WaitForNotificationWithTimeout(interval)) {
      Log(LogLevel::kInfo, "phase_progress",
          {{"phase", phase_}, {"elapsed_s", absl::ToDoubleSeconds(absl::Now() - start_)}});
    }
  });
}

PhaseLog::~PhaseLog() {
  done_.Notify();
  ticker_.join();
  Log(LogLevel::kInfo, "phase_done",
      {{"phase", phase_}, {"s", absl::ToDoubleSeconds(absl::Now() - start_)}});
}

}  // namespace locus::program
