#ifndef LOCUS_SERVER_OBSERVABILITY_RPC_METRICS_H_
#define LOCUS_SERVER_OBSERVABILITY_RPC_METRICS_H_

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/strings/string_view.h"
#include "absl/synchronization/mutex.h"
#include "server/observability/prometheus_text.h"

namespace locus::server::observability {

// Per RPC ("/package.Service/Method") and status code: calls handled and a
// histogram of their durations (receipt of the call to its status, so a
// stream's whole life); per RPC the calls in flight. Fed by the call
// observer (call_observer.h). Thread-safe.
class RpcMetrics {
 public:
  // Upper bounds (seconds) of the duration histogram's buckets.
  static const std::vector<double>& BucketBounds();

  void Started(absl::string_view method);
  // `code`: the gRPC status code's name ("OK", "INVALID_ARGUMENT", ...).
  void Finished(absl::string_view method, absl::string_view code, double seconds);

  // locus_grpc_server_started_total, _handled_total, _handling_seconds,
  // _in_flight.
  void Write(PrometheusText* out) const;

  // Calls of `method` finished with `code`, for tests.
  uint64_t handled(absl::string_view method, absl::string_view code) const;

 private:
  struct Series {
    std::vector<uint64_t> buckets;  // one per bound, then +Inf
    double sum_s = 0.0;
    uint64_t count = 0;
  };
  mutable absl::Mutex mutex_;
  std::map<std::pair<std::string, std::string>, Series> finished_ ABSL_GUARDED_BY(mutex_);
  std::map<std::string, int64_t> in_flight_ ABSL_GUARDED_BY(mutex_);
  std::map<std::string, uint64_t> started_ ABSL_GUARDED_BY(mutex_);
};

// "/locus.v1.TerrainMapService/GetStats" -> {"locus.v1.TerrainMapService", "GetStats"}.
std::pair<std::string, std::string> SplitMethod(absl::string_view method);

}  // namespace locus::server::observability

#endif  // LOCUS_SERVER_OBSERVABILITY_RPC_METRICS_H_
