#ifndef LOCUS_CLIENT_LOAD_LATENCY_RECORDER_H_
#define LOCUS_CLIENT_LOAD_LATENCY_RECORDER_H_

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "absl/status/status.h"

namespace locus::load {

// The outcome of one request: its latency (from the intended send time in
// an open-loop run) and its status code.
struct RequestOutcome {
  double latency_ms = 0.0;
  absl::StatusCode code = absl::StatusCode::kOk;
};

// Exact latency figures of a run (every sample is kept: a run is bounded in
// requests and time). Not thread-safe: each in-flight slot records into its
// own recorder and they are merged at the end.
class LatencyRecorder {
 public:
  void Record(const RequestOutcome& outcome);
  void Merge(const LatencyRecorder& other);

  uint64_t count() const { return latencies_ms_.size(); }
  // Requests by status code name ("OK", "RESOURCE_EXHAUSTED", ...).
  const std::map<std::string, uint64_t>& codes() const { return codes_; }
  uint64_t errors() const;

  // The q-quantile (0 <= q <= 1) of every request's latency, nearest rank;
  // 0 when nothing was recorded. Sorts the samples on first use.
  double Quantile(double q);
  double Mean() const;

  // Counts of latencies in `buckets` buckets spaced evenly between the
  // fastest and the slowest request, as (upper bound ms, count).
  std::vector<std::pair<double, uint64_t>> Histogram(int buckets);

 private:
  std::vector<double> latencies_ms_;
  std::map<std::string, uint64_t> codes_;
  bool sorted_ = true;
};

}  // namespace locus::load

#endif  // LOCUS_CLIENT_LOAD_LATENCY_RECORDER_H_
