#include "client/load/latency_recorder.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace locus::load {

void LatencyRecorder::Record(const RequestOutcome& outcome) {
  latencies_ms_.push_back(outcome.latency_ms);
  ++codes_[absl::StatusCodeToString(outcome.code)];
  sorted_ = latencies_ms_.size() < 2 ||
            (sorted_ && latencies_ms_[latencies_ms_.size() - 2] <= outcome.latency_ms);
}

void LatencyRecorder::Merge(const LatencyRecorder& other) {
  latencies_ms_.insert(latencies_ms_.end(), other.latencies_ms_.begin(), other.latencies_ms_.end());
  for (const auto& [code, n] : other.codes_) codes_[code] += n;
  sorted_ = false;
}

uint64_t LatencyRecorder::errors() const {
  uint64_t errors = 0;
  for (const auto& [code, n] : codes_) {
    if (code != "OK") errors += n;
  }
  return errors;
}

double LatencyRecorder::Quantile(double q) {
  if (latencies_ms_.empty()) return 0.0;
  if (!sorted_) {
    std::sort(latencies_ms_.begin(), latencies_ms_.end());
    sorted_ = true;
  }
  const double clamped = std::clamp(q, 0.0, 1.0);
  const auto rank = static_cast<size_t>(std::ceil(clamped * latencies_ms_.size()));
  return latencies_ms_[std::clamp<size_t>(rank, 1, latencies_ms_.size()) - 1];
}

double LatencyRecorder::Mean() const {
  if (latencies_ms_.empty()) return 0.0;
  return std::accumulate(latencies_ms_.begin(), latencies_ms_.end(), 0.0) / latencies_ms_.size();
}

std::vector<std::pair<double, uint64_t>> LatencyRecorder::Histogram(int buckets) {
  std::vector<std::pair<double, uint64_t>> out;
  if (latencies_ms_.empty() || buckets < 1) return out;
  const double lo = Quantile(0.0);
  const double hi = Quantile(1.0);
  const double width = (hi - lo) / buckets;
  for (int b = 0; b < buckets; ++b) out.emplace_back(lo + width * (b + 1), 0);
  for (double latency : latencies_ms_) {
    const int b = width > 0.0 ? static_cast<int>((latency - lo) / width) : 0;
    ++out[std::clamp(b, 0, buckets - 1)].second;
  }
  return out;
}

}  // namespace locus::load
