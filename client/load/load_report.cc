#include "client/load/load_report.h"

#include <algorithm>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "client/json_string.h"

namespace locus::load {
namespace {

constexpr int kHistogramBuckets = 10;
constexpr int kHistogramBarWidth = 40;

const std::vector<std::pair<const char*, double>>& Quantiles() {
  static const auto* quantiles = new std::vector<std::pair<const char*, double>>{
      {"p50", 0.5}, {"p90", 0.9}, {"p99", 0.99}, {"p99.9", 0.999}};
  return *quantiles;
}

double Qps(const LoadResult& result) {
  const double seconds = absl::ToDoubleSeconds(result.elapsed);
  return seconds > 0.0 ? result.latencies.count() / seconds : 0.0;
}

std::string Mode(const RunDescription& run) {
  return run.rate_per_s > 0.0 ? absl::StrFormat("open loop at %.6g/s", run.rate_per_s)
                              : std::string("closed loop");
}

std::string JsonCodes(const LatencyRecorder& l) {
  std::vector<std::string> codes;
  for (const auto& [code, n] : l.codes()) codes.push_back(absl::StrFormat("\"%s\": %d", code, n));
  return absl::StrCat("{", absl::StrJoin(codes, ", "), "}");
}

double IntervalStartS(const LoadResult& result, std::size_t k) {
  return absl::ToDoubleSeconds(result.interval) * static_cast<double>(k);
}

}  // namespace

std::string FormatTextReport(const RunDescription& run, LoadResult& result) {
  LatencyRecorder& l = result.latencies;
  std::string out = absl::StrFormat(
      "locus-load: %s mix against %s, concurrency %d, %s\n\nSummary:\n"
      "  Count:        %d (after %d warm-up requests)\n  Total:        %.3f s\n"
      "  Requests/sec: %.1f\n  Fastest:      %.3f ms\n  Average:      %.3f ms\n"
      "  Slowest:      %.3f ms\n\nLatency distribution:\n",
      run.mix, run.server, run.concurrency, Mode(run), l.count(), result.warmup_requests,
      absl::ToDoubleSeconds(result.elapsed), Qps(result), l.Quantile(0.0), l.Mean(),
      l.Quantile(1.0));
  for (const auto& [name, q] : Quantiles()) {
    absl::StrAppendFormat(&out, "  %-6s %10.3f ms\n", name, l.Quantile(q));
  }
  out += "\nLatency histogram (ms, upper bound of each bucket):\n";
  const auto histogram = l.Histogram(kHistogramBuckets);
  uint64_t tallest = 1;
  for (const auto& [upper, n] : histogram) tallest = std::max(tallest, n);
  for (const auto& [upper, n] : histogram) {
    absl::StrAppendFormat(&out, "  %10.3f [%d]\t|%s\n", upper, n,
                          std::string(n * kHistogramBarWidth / tallest, '#'));
  }
  out += "\nStatus code distribution:\n";
  for (const auto& [code, n] : l.codes()) absl::StrAppendFormat(&out, "  [%s] %d\n", code, n);
  if (!result.by_interval.empty()) {
    out +=
        "\nLatency by interval (requests by due time; errors: not OK):\n"
        "    from s   count  errors    p50 ms    p99 ms    max ms\n";
    for (std::size_t k = 0; k < result.by_interval.size(); ++k) {
      LatencyRecorder& w = result.by_interval[k];
      absl::StrAppendFormat(&out, "  %8.1f %7d %7d %9.3f %9.3f %9.3f\n", IntervalStartS(result, k),
                            w.count(), w.errors(), w.Quantile(0.5), w.Quantile(0.99),
                            w.Quantile(1.0));
    }
  }
  return out;
}

std::string FormatJsonReport(const RunDescription& run, LoadResult& result) {
  LatencyRecorder& l = result.latencies;
  std::vector<std::string> latency = {absl::StrFormat("\"min\": %.6g", l.Quantile(0.0)),
                                      absl::StrFormat("\"mean\": %.6g", l.Mean()),
                                      absl::StrFormat("\"max\": %.6g", l.Quantile(1.0))};
  for (const auto& [name, q] : Quantiles()) {
    std::string key = name;
    key.erase(std::remove(key.begin(), key.end(), '.'), key.end());
    latency.push_back(absl::StrFormat("\"%s\": %.6g", key, l.Quantile(q)));
  }
  std::vector<std::string> histogram;
  for (const auto& [upper, n] : l.Histogram(kHistogramBuckets)) {
    histogram.push_back(absl::StrFormat("{\"upper_ms\": %.6g, \"count\": %d}", upper, n));
  }
  std::vector<std::string> intervals;
  for (std::size_t k = 0; k < result.by_interval.size(); ++k) {
    LatencyRecorder& w = result.by_interval[k];
    intervals.push_back(absl::StrFormat(
        "{\"start_s\": %.6g, \"count\": %d, \"errors\": %d, \"p50\": %.6g, \"p99\": %.6g, "
        "\"max\": %.6g, \"status\": %s}",
        IntervalStartS(result, k), w.count(), w.errors(), w.Quantile(0.5), w.Quantile(0.99),
        w.Quantile(1.0), JsonCodes(w)));
  }
  return absl::StrFormat(
      "{\"server\": %s, \"mix\": %s, \"concurrency\": %d, \"rate_per_s\": %.6g, "
      "\"count\": %d, \"warmup_requests\": %d, \"errors\": %d, \"total_s\": %.6g, "
      "\"qps\": %.6g, \"latency_ms\": {%s}, \"histogram\": [%s], \"status\": %s, "
      "\"interval_s\": %.6g, \"intervals\": [%s]}\n",
      client::JsonString(run.server), client::JsonString(run.mix), run.concurrency, run.rate_per_s,
      l.count(), result.warmup_requests, l.errors(), absl::ToDoubleSeconds(result.elapsed),
      Qps(result), absl::StrJoin(latency, ", "), absl::StrJoin(histogram, ", "), JsonCodes(l),
      absl::ToDoubleSeconds(result.interval), absl::StrJoin(intervals, ",\n  "));
}

}  // namespace locus::load
