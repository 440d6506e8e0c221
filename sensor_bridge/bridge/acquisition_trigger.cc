#include "sensor_bridge/bridge/acquisition_trigger.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"

namespace locus::bridge {

absl::StatusOr<std::string> AcquisitionTrigger::Fire() {
  std::unique_lock<std::mutex> lock(mutex_);
  if (closed_.has_value()) return *closed_;
  if (queue_.size() >= static_cast<std::size_t>(kMaxPendingTriggers)) {
    return absl::ResourceExhaustedError(
        absl::StrCat(queue_.size(), " acquisitions already wait; try again after one is done"));
  }
  const uint64_t ticket = next_ticket_++;
  queue_.push_back(ticket);
  answers_[ticket] = std::nullopt;
  ++requests_;
  changed_.notify_all();
  changed_.wait(lock, [&] { return answers_[ticket].has_value(); });
  absl::StatusOr<std::string> answer = *std::move(answers_[ticket]);
  answers_.erase(ticket);
  return answer;
}

bool AcquisitionTrigger::Post() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (closed_.has_value() || !queue_.empty()) return false;
  queue_.push_back(next_ticket_++);
  ++requests_;
  changed_.notify_all();
  return true;
}

std::optional<uint64_t> AcquisitionTrigger::Wait() {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return closed_.has_value() || !queue_.empty(); });
  if (closed_.has_value()) return std::nullopt;
  const uint64_t ticket = queue_.front();
  queue_.pop_front();
  return ticket;
}

void AcquisitionTrigger::Complete(uint64_t ticket, absl::StatusOr<std::string> result) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = answers_.find(ticket);
  if (it == answers_.end()) return;  // posted: nobody waits
  it->second = std::move(result);
  changed_.notify_all();
}

void AcquisitionTrigger::Close(const absl::Status& why) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (closed_.has_value()) return;
  closed_ = why;
  for (const uint64_t ticket : queue_) {
    auto it = answers_.find(ticket);
    if (it != answers_.end()) it->second = why;
  }
  queue_.clear();
  changed_.notify_all();
}

int64_t AcquisitionTrigger::requests() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return requests_;
}

PeriodicTrigger::PeriodicTrigger(AcquisitionTrigger& trigger, absl::Duration period)
    : thread_([&trigger, period](StoppableThread::Sleeper& sleeper) {
        for (absl::Time next = absl::Now(); !sleeper.SleepUntil(next); next += period) {
          trigger.Post();
        }
      }) {}

SimulatedWalkingSystem::SimulatedWalkingSystem(AcquisitionTrigger& trigger, double moves_per_s)
    : thread_([&trigger, moves_per_s](StoppableThread::Sleeper& sleeper) {
        const absl::Time start = absl::Now();
        for (int64_t move = 0;; ++move) {
          const absl::Time due =
              moves_per_s > 0.0 ? start + absl::Seconds(move / moves_per_s) : absl::Now();
          if (sleeper.SleepUntil(due)) return;
          // The move is complete: the scanner acquires at the new pose.
          if (!trigger.Fire().ok()) return;
        }
      }) {}

}  // namespace locus::bridge
