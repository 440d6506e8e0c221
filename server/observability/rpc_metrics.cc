#include "server/observability/rpc_metrics.h"

#include <algorithm>

namespace locus::server::observability {

const std::vector<double>& RpcMetrics::BucketBounds() {
  // A foothold map takes milliseconds, a site map up to a second; streams
  // and watches live for minutes.
  static const std::vector<double> bounds = {
      0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10, 30, 60, 300};
  return bounds;
}

std::pair<std::string, std::string> SplitMethod(absl::string_view method) {
  if (!method.empty() && method.front() == '/') method.remove_prefix(1);
  const std::size_t slash = method.find('/');
  if (slash == absl::string_view::npos) return {std::string(method), ""};
  return {std::string(method.substr(0, slash)), std::string(method.substr(slash + 1))};
}

void RpcMetrics::Started(absl::string_view method) {
  absl::MutexLock lock(&mutex_);
  ++in_flight_[std::string(method)];
  ++started_[std::string(method)];
}

void RpcMetrics::Finished(absl::string_view method, absl::string_view code, double seconds) {
  const std::vector<double>& bounds = BucketBounds();
  const std::size_t bucket =
      std::lower_bound(bounds.begin(), bounds.end(), seconds) - bounds.begin();
  absl::MutexLock lock(&mutex_);
  --in_flight_[std::string(method)];
  Series& series = finished_[{std::string(method), std::string(code)}];
  if (series.buckets.empty()) series.buckets.assign(bounds.size() + 1, 0);
  ++series.buckets[bucket];
  series.sum_s += seconds;
  ++series.count;
}

uint64_t RpcMetrics::handled(absl::string_view method, absl::string_view code) const {
  absl::MutexLock lock(&mutex_);
  const auto it = finished_.find({std::string(method), std::string(code)});
  return it == finished_.end() ? 0 : it->second.count;
}

void RpcMetrics::Write(PrometheusText* out) const {
  absl::MutexLock lock(&mutex_);
  const auto labels = [](const std::string& method) {
    auto [service, name] = SplitMethod(method);
    return Labels{{"grpc_service", std::move(service)}, {"grpc_method", std::move(name)}};
  };
  out->Family("locus_grpc_server_started_total", "counter", "RPCs started, by method.");
  for (const auto& [method, count] : started_) {
    out->Sample("locus_grpc_server_started_total", labels(method), static_cast<double>(count));
  }
  out->Family("locus_grpc_server_in_flight", "gauge", "RPCs in progress, by method.");
  for (const auto& [method, count] : in_flight_) {
    out->Sample("locus_grpc_server_in_flight", labels(method), static_cast<double>(count));
  }
  out->Family("locus_grpc_server_handled_total", "counter",
              "RPCs finished, by method and status code.");
  for (const auto& [key, series] : finished_) {
    Labels with_code = labels(key.first);
    with_code.emplace_back("grpc_code", key.second);
    out->Sample("locus_grpc_server_handled_total", with_code, static_cast<double>(series.count));
  }
  out->Family("locus_grpc_server_handling_seconds", "histogram",
              "Time from receiving an RPC to sending its status (a stream's whole life), by "
              "method and status code.");
  for (const auto& [key, series] : finished_) {
    Labels with_code = labels(key.first);
    with_code.emplace_back("grpc_code", key.second);
    out->Histogram("locus_grpc_server_handling_seconds", with_code, BucketBounds(), series.buckets,
                   series.sum_s);
  }
}

}  // namespace locus::server::observability
