#ifndef LOCUS_SENSOR_BRIDGE_BRIDGE_DELIVERY_PROGRESS_H_
#define LOCUS_SENSOR_BRIDGE_BRIDGE_DELIVERY_PROGRESS_H_

// What the operator sees of a bridge run: frames acquired / sent / acked /
// spooled / dropped and the send rate, on one line redrawn in place when
// stderr is a terminal, as a periodic log event otherwise; and the summary
// at the end. On a terminal the other lines of the run (one per frame, the
// retries, the log's events) go through the reporter, which prints them
// above the display, so that the display stays one whole line at the bottom.

#include <cstdint>
#include <cstdio>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>

#include "absl/time/time.h"
#include "sensor_bridge/bridge/frame_spool.h"
#include "sensor_bridge/bridge/stoppable_thread.h"

namespace locus::bridge {

// Counts of one run (resumed: frames found in the spool at the start).
struct BridgeCounters {
  int64_t acquired = 0;    // taken from the source
  int64_t resumed = 0;     // waiting in the spool from an earlier run
  int64_t sent = 0;        // sends, re-sends included
  int64_t acked = 0;       // acked OK
  int64_t duplicates = 0;  // of which stored before
  int64_t refused = 0;     // refused for good
  int64_t dropped = 0;     // dropped from a full spool (or lost from memory at the end)
  int64_t spooled = 0;     // waiting in the spool now
  int64_t damaged = 0;     // spool files found unreadable
  int64_t retries = 0;
  int64_t streams = 0;
  // An on-disk spool's totals over every run of it, crashed runs included.
  std::optional<SpoolTotals> spool_totals;

  int64_t lost() const { return refused + dropped + damaged; }
};

// "acquired 12 | sent 13 | acked 12 | spooled 1 | dropped 0 | 4.1 frames/s"
// (refused and damaged appear once non-zero); `send_rate` in frames/s.
std::string ProgressLine(const BridgeCounters& counters, double send_rate);

// The info event "progress": acquired, sent, acked, spooled, dropped,
// refused, damaged and frames_per_s (`send_rate`), through program/'s log.
void LogProgress(const BridgeCounters& counters, double send_rate);

// The last lines of a run:
//   summary: F frames, A acked (D duplicates), R refused, T retries, S streams;
//     acquired Q, resumed P from the spool, dropped X, left in the spool L
// on one line (F = Q + P). With an on-disk spool, its totals:
//   spool, every run: T taken, A acked (D duplicates), R refused, X dropped,
//     Y damaged, W waiting
// Then, when something was lost, a line naming it ("LOST: ...").
std::string SummaryText(const BridgeCounters& counters);

// The columns of the terminal `out` is, 0 when it is not one (or says none).
int TerminalColumns(std::FILE* out);

// Shows ProgressLine every `interval` on `out` until Stop(): redrawn in place
// ("\r", erase line) when `terminal`, cut to the terminal's width so that it
// never wraps (for a person watching, not a log); else logs the event
// "progress" (LogProgress) each time. The rate is the sends of the last
// interval.
class ProgressReporter {
 public:
  ProgressReporter(std::function<BridgeCounters()> counters, std::FILE* out, bool terminal,
                   absl::Duration interval);
  ~ProgressReporter();  // Stop()
  // Ends the display (a terminal's line is finished with a newline). Not
  // thread-safe.
  void Stop();

  // Writes `text` (whole lines) to `stream`, which may be the same terminal
  // as `out`: on a terminal the display is erased first and redrawn after,
  // so neither is cut into the other. Thread-safe; after Stop() it only
  // writes.
  void PrintAbove(std::FILE* stream, std::string_view text);
  // Runs `write` (a log event: program/'s log writes to stderr, the
  // display's terminal) with the display erased, and redraws it after.
  // Thread-safe.
  void WithDisplayErased(const std::function<void()>& write);

 private:
  void Loop(StoppableThread::Sleeper& sleeper);
  void DrawLocked();  // the display as last computed, on a terminal

  const std::function<BridgeCounters()> counters_;
  std::FILE* const out_;
  const bool terminal_;
  const absl::Duration interval_;
  bool stopped_ = false;
  std::mutex output_mutex_;  // one writer at a time on out_ and the streams beside it
  std::string line_;         // guarded by output_mutex_; "" until first drawn
  bool shown_ = false;       // guarded by output_mutex_; the display is on screen
  StoppableThread thread_;   // last: it runs Loop on the members above
};

}  // namespace locus::bridge

#endif  // LOCUS_SENSOR_BRIDGE_BRIDGE_DELIVERY_PROGRESS_H_
