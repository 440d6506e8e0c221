#include "program/log_rate_limit.h"

namespace locus::program {

LogRateLimit::Admission LogRateLimit::Admit(absl::string_view key, absl::Time now) {
  absl::MutexLock lock(&mutex_);
  Window& window = windows_[key];
  if (now - window.start >= absl::Seconds(1)) {
    window.start = now;
    window.logged = 0;
  }
  if (window.logged >= lines_per_second_) {
    ++window.suppressed;
    return {};
  }
  ++window.logged;
  Admission admitted{.log = true, .suppressed = window.suppressed};
  window.suppressed = 0;
  return admitted;
}

}  // namespace locus::program
