#include "client/map_pushback.h"

#include <random>

#include "proto/status_details.h"

namespace locus::client {

std::optional<absl::Duration> PushbackWait(const absl::Status& status, int attempts,
                                           absl::Duration time_left, const MapPushbackRetry& policy,
                                           double draw) {
  if (status.code() != absl::StatusCode::kResourceExhausted) return std::nullopt;
  if (attempts >= policy.max_attempts) return std::nullopt;
  const std::optional<absl::Duration> delay = proto::RetryDelayOf(status);
  if (!delay.has_value() || *delay > policy.max_delay) return std::nullopt;
  const absl::Duration wait = *delay * (1.0 + policy.jitter * draw);
  // A call that could only start at its deadline would fail
  // DEADLINE_EXCEEDED: the refusal, with its time to come back, says more.
  if (wait >= time_left) return std::nullopt;
  return wait;
}

double PushbackDraw() {
  thread_local std::minstd_rand generator{std::random_device{}()};
  return std::uniform_real_distribution<double>(0.0, 1.0)(generator);
}

}  // namespace locus::client
