#include "client/load/load_runner.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "grpcpp/grpcpp.h"

namespace locus::load {
namespace {

// One request in flight at a time; its outcomes are recorded here and merged
// at the end, so recording takes no lock.
struct Slot {
  std::unique_ptr<grpc::ClientContext> context;
  v1::MapRequest request;
  v1::ElevationMap reply;
  absl::Time due;
  bool measured = false;
  LatencyRecorder latencies;
  std::vector<LatencyRecorder> by_interval;
  uint64_t warmup_requests = 0;
};

// Runs on the calling thread, which alone starts calls and creates and
// destroys their contexts; gRPC's callbacks only record the outcome and hand
// the slot back. So no context dies inside its own call's callback, and
// every context is gone before Execute returns and the channel can go.
class Run {
 public:
  Run(v1::TerrainMapService::Stub& stub, MapRequestMix& mix, const LoadOptions& options)
      : stub_(stub),
        mix_(mix),
        options_(options),
        slots_(options.concurrency),
        start_(absl::Now()),
        measure_start_(start_ + options.warmup) {
    for (Slot& slot : slots_) free_slots_.push_back(&slot);
  }

  LoadResult Execute() {
    for (uint64_t i = 0;; ++i) {
      Slot* slot = TakeFreeSlot();
      // Closed loop: due as soon as a caller is free. Open loop: request i is
      // due at start + i / rate, whether or not a slot was free then.
      absl::Time due = absl::Now();
      if (open_loop()) {
        due = start_ + absl::Seconds(i / options_.rate_per_s);
        absl::SleepFor(due - absl::Now());
      }
      bool measured = false;
      if (!Admit(due, &measured)) {
        Release(slot);
        break;
      }
      Start(slot, due, measured);
    }
    absl::MutexLock lock(&mutex_);
    mutex_.Await(absl::Condition(
        +[](int* n) { return *n == 0; }, &in_flight_));
    LoadResult result;
    result.interval = options_.interval;
    for (const Slot& slot : slots_) {
      result.latencies.Merge(slot.latencies);
      result.warmup_requests += slot.warmup_requests;
      if (result.by_interval.size() < slot.by_interval.size()) {
        result.by_interval.resize(slot.by_interval.size());
      }
      for (std::size_t k = 0; k < slot.by_interval.size(); ++k) {
        result.by_interval[k].Merge(slot.by_interval[k]);
      }
    }
    result.elapsed = std::max(last_completion_ - measure_start_, absl::ZeroDuration());
    return result;
  }

 private:
  bool open_loop() const { return options_.rate_per_s > 0.0; }

  // Whether a request due at `due` belongs to the run, and to its measured
  // part (`*measured`).
  bool Admit(absl::Time due, bool* measured) {
    *measured = due >= measure_start_;
    if (!*measured) return true;
    if (options_.requests > 0) return measured_issued_++ < options_.requests;
    return due < measure_start_ + options_.duration;
  }

  Slot* TakeFreeSlot() {
    absl::MutexLock lock(&mutex_);
    mutex_.Await(absl::Condition(
        +[](std::vector<Slot*>* free) { return !free->empty(); }, &free_slots_));
    Slot* slot = free_slots_.back();
    free_slots_.pop_back();
    ++in_flight_;
    return slot;
  }

  void Start(Slot* slot, absl::Time due, bool measured) {
    slot->due = due;
    slot->measured = measured;
    slot->request = mix_.Next();
    slot->reply.Clear();
    slot->context = std::make_unique<grpc::ClientContext>();
    slot->context->set_deadline(absl::ToChronoTime(absl::Now() + options_.deadline));
    stub_.async()->GetElevationMap(
        slot->context.get(), &slot->request, &slot->reply,
        [this, slot](const grpc::Status& status) { Complete(slot, status); });
  }

  void Complete(Slot* slot, const grpc::Status& status) {
    const absl::Time done = absl::Now();
    if (slot->measured) {
      const RequestOutcome outcome{absl::ToDoubleMilliseconds(done - slot->due),
                                   static_cast<absl::StatusCode>(status.error_code())};
      slot->latencies.Record(outcome);
      if (options_.interval > absl::ZeroDuration()) {
        const auto k = static_cast<std::size_t>((slot->due - measure_start_) / options_.interval);
        if (slot->by_interval.size() <= k) slot->by_interval.resize(k + 1);
        slot->by_interval[k].Record(outcome);
      }
    } else {
      ++slot->warmup_requests;
    }
    {
      absl::MutexLock lock(&mutex_);
      if (slot->measured) last_completion_ = std::max(last_completion_, done);
    }
    Release(slot);
  }

  void Release(Slot* slot) {
    absl::MutexLock lock(&mutex_);
    free_slots_.push_back(slot);
    --in_flight_;
  }

  v1::TerrainMapService::Stub& stub_;
  MapRequestMix& mix_;
  const LoadOptions options_;
  std::vector<Slot> slots_;
  const absl::Time start_;
  const absl::Time measure_start_;
  uint64_t measured_issued_ = 0;  // touched by the calling thread only

  absl::Mutex mutex_;
  // Taken slots: in flight, or about to be.
  int in_flight_ ABSL_GUARDED_BY(mutex_) = 0;
  std::vector<Slot*> free_slots_ ABSL_GUARDED_BY(mutex_);
  absl::Time last_completion_ ABSL_GUARDED_BY(mutex_) = absl::InfinitePast();
};

}  // namespace

absl::Status ValidateLoadOptions(const LoadOptions& options) {
  if (options.concurrency < 1 || options.concurrency > 10000) {
    return absl::InvalidArgumentError("--concurrency: must be in [1, 10000]");
  }
  if ((options.requests > 0) == (options.duration > absl::ZeroDuration())) {
    return absl::InvalidArgumentError("--requests / --duration_s: give exactly one, > 0");
  }
  if (!(options.rate_per_s >= 0.0) || !std::isfinite(options.rate_per_s)) {
    return absl::InvalidArgumentError("--rate: must be finite and >= 0 (0: closed loop)");
  }
  if (options.warmup < absl::ZeroDuration()) {
    return absl::InvalidArgumentError("--warmup_s: must be >= 0");
  }
  if (options.deadline <= absl::ZeroDuration()) {
    return absl::InvalidArgumentError("--deadline_s: must be > 0");
  }
  if (options.interval < absl::ZeroDuration()) {
    return absl::InvalidArgumentError("--interval_s: must be >= 0 (0: no intervals)");
  }
  return absl::OkStatus();
}

LoadResult RunLoad(v1::TerrainMapService::Stub& stub, MapRequestMix& mix,
                   const LoadOptions& options) {
  return Run(stub, mix, options).Execute();
}

}  // namespace locus::load
