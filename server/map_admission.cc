#include "server/map_admission.h"

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "proto/status_details.h"

namespace locus::server {
namespace {

// A map's cost that does not grow with its size (the request, the frame
// selection, the reply), in cell-frames: about a 40 x 50 foothold map.
constexpr uint64_t kFixedUnitsPerMap = 2000;
// Before any map has been measured: a foothold map (1,600 cells, 3 frames)
// of about 1 ms on one core.
constexpr double kInitialSecondsPerUnit = 1.5e-7;
// How much one measured map moves the rate (an exponential average over
// about the last 20 maps).
constexpr double kRateWeight = 0.05;
// A client told to come back sooner than this would only be refused again.
constexpr absl::Duration kLeastRetryDelay = absl::Milliseconds(10);

}  // namespace

uint64_t MapWorkUnits(int64_t cells, int64_t frames) {
  return static_cast<uint64_t>(std::max<int64_t>(cells, 0)) *
             static_cast<uint64_t>(std::max<int64_t>(frames, 1)) +
         kFixedUnitsPerMap;
}

MapAdmission::MapAdmission(int threads, absl::Duration max_queue_delay)
    : threads_(std::max(threads, 1)),
      max_queue_delay_(max_queue_delay),
      seconds_per_unit_(kInitialSecondsPerUnit) {}

absl::Status MapAdmission::CheckOpen(absl::string_view method) {
  absl::Duration wait;
  {
    absl::MutexLock lock(&mutex_);
    wait = WaitLocked(0);
  }
  if (wait <= max_queue_delay_) return absl::OkStatus();
  return Refusal(method, wait);
}

absl::Status MapAdmission::Admit(absl::string_view method, uint64_t units) {
  absl::Duration wait;
  {
    absl::MutexLock lock(&mutex_);
    wait = WaitLocked(0);
    if (queued_units_ == 0 || WaitLocked(units) <= max_queue_delay_) {
      queued_units_ += units;
      return absl::OkStatus();
    }
  }
  return Refusal(method, wait);
}

void MapAdmission::Leave(uint64_t units) {
  absl::MutexLock lock(&mutex_);
  queued_units_ -= std::min(units, queued_units_);
}

void MapAdmission::Record(uint64_t units, absl::Duration elapsed) {
  if (units == 0) return;
  const double seconds_per_unit = absl::ToDoubleSeconds(elapsed) / static_cast<double>(units);
  absl::MutexLock lock(&mutex_);
  seconds_per_unit_ += kRateWeight * (seconds_per_unit - seconds_per_unit_);
}

absl::Duration MapAdmission::EstimatedWait() const {
  absl::MutexLock lock(&mutex_);
  return WaitLocked(0);
}

uint64_t MapAdmission::queued_units() const {
  absl::MutexLock lock(&mutex_);
  return queued_units_;
}

uint64_t MapAdmission::refused() const {
  absl::MutexLock lock(&mutex_);
  return refused_;
}

absl::Duration MapAdmission::WaitLocked(uint64_t units) const {
  return absl::Seconds(static_cast<double>(queued_units_ + units) * seconds_per_unit_ / threads_);
}

absl::Status MapAdmission::Refusal(absl::string_view method, absl::Duration wait) {
  {
    absl::MutexLock lock(&mutex_);
    ++refused_;
  }
  const absl::Duration retry_delay = std::max(wait - max_queue_delay_, kLeastRetryDelay);
  return proto::WithRetryDelay(
      absl::ResourceExhaustedError(
          absl::StrCat(method, ": the map workers are busy (about ", absl::FormatDuration(wait),
                       " of queued work, beyond the ", absl::FormatDuration(max_queue_delay_),
                       " a map may wait); retry in ", absl::FormatDuration(retry_delay))),
      retry_delay);
}

}  // namespace locus::server
