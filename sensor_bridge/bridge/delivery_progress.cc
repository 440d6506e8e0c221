#include "sensor_bridge/bridge/delivery_progress.h"

#include <sys/ioctl.h>
#include <unistd.h>

#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "program/logging.h"

namespace locus::bridge {

std::string ProgressLine(const BridgeCounters& c, double send_rate) {
  std::string line = absl::StrFormat("acquired %d | sent %d | acked %d | spooled %d | dropped %d",
                                     c.acquired, c.sent, c.acked, c.spooled, c.dropped);
  if (c.refused > 0) absl::StrAppend(&line, " | refused ", c.refused);
  if (c.damaged > 0) absl::StrAppend(&line, " | damaged ", c.damaged);
  absl::StrAppend(&line, absl::StrFormat(" | %.1f frames/s", send_rate));
  return line;
}

void LogProgress(const BridgeCounters& c, double send_rate) {
  program::Log(program::LogLevel::kInfo, "progress",
               {{"acquired", c.acquired},
                {"sent", c.sent},
                {"acked", c.acked},
                {"spooled", c.spooled},
                {"dropped", c.dropped},
                {"refused", c.refused},
                {"damaged", c.damaged},
                {"frames_per_s", send_rate}});
}

std::string SummaryText(const BridgeCounters& c) {
  std::string text = absl::StrFormat(
      "summary: %d frames, %d acked (%d duplicates), %d refused, %d retries, %d streams; "
      "acquired %d, resumed %d from the spool, dropped %d, left in the spool %d\n",
      c.acquired + c.resumed, c.acked, c.duplicates, c.refused, c.retries, c.streams, c.acquired,
      c.resumed, c.dropped, c.spooled);
  if (c.spool_totals.has_value()) {
    const SpoolTotals& t = *c.spool_totals;
    absl::StrAppend(&text, absl::StrFormat("spool, every run: %d taken, %d acked (%d duplicates), "
                                           "%d refused, %d dropped, %d damaged, %d waiting\n",
                                           t.taken, t.acked, t.duplicates, t.refused, t.dropped,
                                           t.damaged, c.spooled));
  }
  if (c.lost() > 0) {
    absl::StrAppend(&text,
                    absl::StrFormat("LOST: %d frame(s): %d refused by the server, %d dropped "
                                    "from the spool, %d damaged in the spool\n",
                                    c.lost(), c.refused, c.dropped, c.damaged));
  }
  return text;
}

int TerminalColumns(std::FILE* out) {
  winsize size{};
  if (::ioctl(::fileno(out), TIOCGWINSZ, &size) != 0) return 0;
  return size.ws_col;
}

ProgressReporter::ProgressReporter(std::function<BridgeCounters()> counters, std::FILE* out,
                                   bool terminal, absl::Duration interval)
    : counters_(std::move(counters)),
      out_(out),
      terminal_(terminal),
      interval_(interval),
      thread_([this](StoppableThread::Sleeper& sleeper) { Loop(sleeper); }) {}

ProgressReporter::~ProgressReporter() { Stop(); }

void ProgressReporter::Stop() {
  if (stopped_) return;
  stopped_ = true;
  thread_.Stop();
  std::lock_guard<std::mutex> lock(output_mutex_);
  if (shown_) {
    std::fputs("\n", out_);
    std::fflush(out_);
    shown_ = false;
  }
}

void ProgressReporter::DrawLocked() {
  // A line longer than the terminal wraps, and "\r" would then redraw only
  // its last row, leaving the others behind on every update.
  std::string shown = line_;
  const int columns = TerminalColumns(out_);
  if (columns > 1 && shown.size() >= static_cast<std::size_t>(columns)) shown.resize(columns - 1);
  std::fprintf(out_, "\r\x1b[K%s", shown.c_str());
  std::fflush(out_);
  shown_ = true;
}

void ProgressReporter::PrintAbove(std::FILE* stream, std::string_view text) {
  std::lock_guard<std::mutex> lock(output_mutex_);
  const bool redraw = shown_ && ::isatty(::fileno(stream)) == 1;
  if (redraw) {
    std::fputs("\r\x1b[K", out_);
    std::fflush(out_);
  }
  std::fwrite(text.data(), 1, text.size(), stream);
  if (text.empty() || text.back() != '\n') std::fputc('\n', stream);
  std::fflush(stream);
  if (redraw) DrawLocked();
}

void ProgressReporter::WithDisplayErased(const std::function<void()>& write) {
  std::lock_guard<std::mutex> lock(output_mutex_);
  const bool redraw = shown_;
  if (redraw) {
    std::fputs("\r\x1b[K", out_);
    std::fflush(out_);
  }
  write();
  if (redraw) DrawLocked();
}

void ProgressReporter::Loop(StoppableThread::Sleeper& sleeper) {
  int64_t sent_before = counters_().sent;
  absl::Time before = absl::Now();
  while (true) {
    const bool stopping = sleeper.SleepFor(interval_);
    const BridgeCounters now = counters_();
    const absl::Time at = absl::Now();
    const double seconds = absl::ToDoubleSeconds(at - before);
    const double rate = seconds > 0.0 ? (now.sent - sent_before) / seconds : 0.0;
    sent_before = now.sent;
    before = at;
    std::lock_guard<std::mutex> lock(output_mutex_);
    // A terminal's line shows the end state too; a log has the summary.
    if (terminal_) {
      line_ = ProgressLine(now, rate);
      DrawLocked();
    } else if (!stopping) {
      LogProgress(now, rate);
    }
    if (stopping) return;
  }
}

}  // namespace locus::bridge
