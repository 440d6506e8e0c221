#ifndef LOCUS_PROGRAM_LOG_RATE_LIMIT_H_
#define LOCUS_PROGRAM_LOG_RATE_LIMIT_H_

// A bound on the lines one kind of event may log, for events a peer can
// cause at will (a refused call): at most `lines_per_second` lines per key
// in each one-second window, the rest counted; the first line of a later
// window reports how many the windows before it held back, so a hostile
// client costs at most a few lines a second, and no refusal goes uncounted.
//
//   LogRateLimit::Admission admitted = limit.Admit(code, absl::Now());
//   if (admitted.log) { if (admitted.suppressed > 0) log "suppressed K"; log the line; }
//
// Keys are few and fixed by the caller (a status code, not a peer's text),
// since each costs a little memory for good. Thread-safe.

#include <cstdint>
#include <string>

#include "absl/base/thread_annotations.h"
#include "absl/container/flat_hash_map.h"
#include "absl/strings/string_view.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"

namespace locus::program {

class LogRateLimit {
 public:
  explicit LogRateLimit(int lines_per_second) : lines_per_second_(lines_per_second) {}

  struct Admission {
    bool log = false;         // log this event's line
    uint64_t suppressed = 0;  // with log: lines of `key` held back since the last one logged
  };
  // Whether an event of `key` happening at `now` may be logged.
  Admission Admit(absl::string_view key, absl::Time now);

 private:
  struct Window {
    absl::Time start = absl::InfinitePast();
    int logged = 0;
    uint64_t suppressed = 0;
  };
  const int lines_per_second_;
  absl::Mutex mutex_;
  absl::flat_hash_map<std::string, Window> windows_ ABSL_GUARDED_BY(mutex_);
};

}  // namespace locus::program

#endif  // LOCUS_PROGRAM_LOG_RATE_LIMIT_H_
