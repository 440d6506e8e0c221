#include "sensor_bridge/bridge/bridge_run.h"

#include <optional>
#include <utility>

#include "absl/strings/str_cat.h"

namespace locus::bridge {

BridgeRun::BridgeRun(FrameSource& source, FrameSpool& spool, FrameDeliverer& deliverer,
                     AcquisitionTrigger& trigger, BridgeRunOptions options)
    : source_(source),
      spool_(spool),
      deliverer_(deliverer),
      trigger_(trigger),
      options_(std::move(options)) {}

BridgeRun::~BridgeRun() {
  if (!joined_ && acquisition_.joinable()) {
    Stop();
    Wait().IgnoreError();
  }
}

void BridgeRun::Start() {
  acquisition_ = std::thread([this] { AcquisitionLoop(); });
  delivery_ = std::thread([this] { DeliveryLoop(); });
}

void BridgeRun::Stop() {
  stop_requested_ = true;
  trigger_.Close(absl::FailedPreconditionError("the bridge is stopping"));
  spool_.Interrupt();
  deliverer_.Cancel();
}

void BridgeRun::Fail(absl::Status status) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!failure_.ok()) return;
    failure_ = std::move(status);
  }
  failed_ = true;
  trigger_.Close(absl::FailedPreconditionError("the bridge has stopped"));
  spool_.Interrupt();
  deliverer_.Cancel();
}

absl::Status BridgeRun::Wait() {
  if (!joined_) {
    acquisition_.join();
    delivery_.join();
    joined_ = true;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  return failure_.ok() ? acquisition_failure_ : failure_;
}

BridgeCounters BridgeRun::counters() const {
  const SpoolCounters spool = spool_.counters();
  BridgeCounters out;
  out.acquired = acquired_.load();
  out.resumed = spool.resumed;
  out.sent = sent_.load();
  out.acked = spool.acked;
  out.duplicates = spool.duplicates;
  out.refused = spool.refused;
  out.dropped = spool.dropped;
  out.spooled = spool.waiting;
  out.damaged = spool.damaged;
  out.retries = retries_.load();
  if (spool_.on_disk()) out.spool_totals = spool.totals;
  return out;
}

absl::StatusOr<std::string> BridgeRun::AcquireOne(int64_t* position) {
  // The frame as it is sent: a replay's recorded bytes untouched.
  absl::StatusOr<std::optional<v1::Frame>> next = source_.NextToSend();
  if (!next.ok()) {
    return absl::Status(next.status().code(),
                        absl::StrCat("frame source: ", next.status().message()));
  }
  if (!next->has_value()) return absl::OutOfRangeError("the source has no more frames");
  const v1::Frame& wire = **next;
  absl::StatusOr<std::vector<std::string>> dropped = spool_.Append(wire, (*position)++);
  if (!dropped.ok()) {
    return absl::Status(dropped.status().code(),
                        absl::StrCat("spooling: ", dropped.status().message()));
  }
  ++acquired_;
  if (!dropped->empty() && options_.on_dropped) options_.on_dropped(*dropped, counters());
  return absl::StrCat(wire.source_id(), "/", wire.frame_id());
}

void BridgeRun::AcquisitionLoop() {
  int64_t position = spool_.resume_position();
  if (absl::Status skipped = source_.SkipFrames(position);
      !skipped.ok() && !absl::IsUnimplemented(skipped)) {
    std::lock_guard<std::mutex> lock(mutex_);
    acquisition_failure_ = absl::Status(
        skipped.code(),
        absl::StrCat("resuming the source at frame ", position, ": ", skipped.message()));
    failed_ = true;
  }
  while (!stop_requested_ && !failed_) {
    std::optional<uint64_t> ticket;
    if (!options_.free_running) {
      ticket = trigger_.Wait();
      if (!ticket.has_value()) break;  // stopping
    }
    absl::StatusOr<std::string> acquired = AcquireOne(&position);
    if (ticket.has_value()) {
      trigger_.Complete(
          *ticket, acquired.ok() ? acquired
                                 : absl::StatusOr<std::string>(
                                       absl::FailedPreconditionError(acquired.status().message())));
    }
    if (absl::IsOutOfRange(acquired.status())) {
      std::lock_guard<std::mutex> lock(mutex_);
      source_ended_ = true;
      break;
    }
    if (!acquired.ok()) {
      // The frames taken before it are still delivered.
      std::lock_guard<std::mutex> lock(mutex_);
      acquisition_failure_ = acquired.status();
      break;
    }
  }
  trigger_.Close(absl::FailedPreconditionError("the source has no more frames"));
  spool_.CloseInput();
}

void BridgeRun::DeliveryLoop() {
  while (std::optional<SpoolEntry> entry = spool_.TakeNext()) {
    const int64_t retries_before = deliverer_.retries();
    FrameOutcome outcome;
    outcome.source_id = entry->frame.source_id();
    outcome.frame_id = entry->frame.frame_id();
    ++sent_;
    outcome.result = deliverer_.Deliver(entry->frame);
    outcome.attempts = deliverer_.last_attempts();
    sent_ += deliverer_.retries() - retries_before;
    retries_ += deliverer_.retries() - retries_before;
    if (outcome.result.ok()) {
      if (absl::Status acked = spool_.Ack(entry->seq, outcome.result->duplicate()); !acked.ok()) {
        Fail(absl::Status(acked.code(), absl::StrCat("spool: ", acked.message())));
      }
    } else if (deliverer_.last_refused()) {
      if (absl::Status refused = spool_.Refuse(entry->seq); !refused.ok()) {
        Fail(absl::Status(refused.code(), absl::StrCat("spool: ", refused.message())));
      }
    } else {
      // Not delivered: it waits in the spool. Cancelled by Stop(), or out of
      // tries (the run stops: no later frame would fare better).
      spool_.Release(entry->seq);
      if (!stop_requested_) Fail(outcome.result.status());
      if (options_.on_frame && !stop_requested_) options_.on_frame(outcome);
      break;
    }
    if (options_.on_frame) options_.on_frame(outcome);
  }
}

}  // namespace locus::bridge
