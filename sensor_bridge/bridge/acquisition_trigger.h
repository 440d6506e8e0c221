#ifndef LOCUS_SENSOR_BRIDGE_BRIDGE_ACQUISITION_TRIGGER_H_
#define LOCUS_SENSOR_BRIDGE_BRIDGE_ACQUISITION_TRIGGER_H_

// What starts an acquisition (paper, section 4.1: the Perception Imaging
// Manager acquires when the walking system completes a body move): each
// request made of the trigger is one frame taken from the source and
// spooled. Requests come from the trigger socket (the walking system,
// trigger_socket.h), from the simulator's walk (SimulatedWalkingSystem) or
// from a period (PeriodicTrigger).

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "sensor_bridge/bridge/stoppable_thread.h"

namespace locus::bridge {

// Requests beyond this many waiting are refused RESOURCE_EXHAUSTED.
inline constexpr int kMaxPendingTriggers = 16;

// Thread-safe.
class AcquisitionTrigger {
 public:
  // Asks for one acquisition and waits for it: the frame taken ("source/id",
  // spooled), or why not (FAILED_PRECONDITION once the source has ended or
  // the bridge stops; RESOURCE_EXHAUSTED when too many requests wait).
  absl::StatusOr<std::string> Fire();
  // Asks for one acquisition without waiting, unless one is waiting already
  // (false then: a period never piles requests up behind a slow source).
  bool Post();

  // The acquisition side: the next request, in order; nullopt once closed.
  std::optional<uint64_t> Wait();
  // Answers request `ticket` (from Wait).
  void Complete(uint64_t ticket, absl::StatusOr<std::string> result);
  // No more acquisitions: waiting and later requests are answered `why`.
  void Close(const absl::Status& why);

  int64_t requests() const;  // accepted so far

 private:
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<uint64_t> queue_;
  std::map<uint64_t, std::optional<absl::StatusOr<std::string>>> answers_;  // of Fire() waiters
  uint64_t next_ticket_ = 1;
  int64_t requests_ = 0;
  std::optional<absl::Status> closed_;
};

// Posts a request every `period` until destroyed.
class PeriodicTrigger {
 public:
  PeriodicTrigger(AcquisitionTrigger& trigger, absl::Duration period);

 private:
  StoppableThread thread_;
};

// The simulator's walking system: completes a body move at most
// `moves_per_s` times a second (0: as fast as frames are taken) and fires
// the trigger after each, until the trigger answers an error (the walk's
// source has ended, or the bridge stops) or it is destroyed (close the
// trigger first: a move may be waiting on it).
class SimulatedWalkingSystem {
 public:
  SimulatedWalkingSystem(AcquisitionTrigger& trigger, double moves_per_s);

 private:
  StoppableThread thread_;
};

}  // namespace locus::bridge

#endif  // LOCUS_SENSOR_BRIDGE_BRIDGE_ACQUISITION_TRIGGER_H_
