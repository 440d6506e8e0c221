#ifndef LOCUS_CLIENT_LOAD_LOAD_REPORT_H_
#define LOCUS_CLIENT_LOAD_LOAD_REPORT_H_

#include <string>

#include "client/load/load_runner.h"

namespace locus::load {

// What the run was, for the report's header.
struct RunDescription {
  std::string server;
  std::string mix;
  int concurrency = 1;
  double rate_per_s = 0.0;  // 0: closed loop
};

// What ghz users read: count, total time, QPS, latency min / mean / p50 /
// p90 / p99 / p99.9 / max, a latency histogram and the requests by status
// code.
std::string FormatTextReport(const RunDescription& run, LoadResult& result);

// The same figures as one JSON object (latencies in ms).
std::string FormatJsonReport(const RunDescription& run, LoadResult& result);

}  // namespace locus::load

#endif  // LOCUS_CLIENT_LOAD_LOAD_REPORT_H_
