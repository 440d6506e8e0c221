#ifndef LOCUS_SERVER_OBSERVABILITY_METRICS_HTTP_SERVER_H_
#define LOCUS_SERVER_OBSERVABILITY_METRICS_HTTP_SERVER_H_

#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "absl/status/statusor.h"

namespace httplib {
class Server;
}

namespace locus::server::observability {

// An HTTP/1.1 server (cpp-httplib) on a port of its own that answers
// GET /metrics with what `render` returns, in Prometheus's text format, and
// 404 to any other path. Two threads serve scrapes; `render` runs on them.
// Stops when destroyed.
class MetricsHttpServer {
 public:
  // Listens on `listen_address` ("HOST:PORT", "[v6]:PORT"; port 0 picks a
  // free one). INVALID_ARGUMENT naming --metrics_listen for a bad address,
  // UNAVAILABLE when it cannot be bound.
  static absl::StatusOr<std::unique_ptr<MetricsHttpServer>> Start(
      const std::string& listen_address, std::function<std::string()> render);
  ~MetricsHttpServer();
  MetricsHttpServer(const MetricsHttpServer&) = delete;
  MetricsHttpServer& operator=(const MetricsHttpServer&) = delete;

  int port() const { return port_; }

 private:
  MetricsHttpServer() = default;
  std::unique_ptr<httplib::Server> http_;
  std::thread thread_;
  int port_ = 0;
};

}  // namespace locus::server::observability

#endif  // LOCUS_SERVER_OBSERVABILITY_METRICS_HTTP_SERVER_H_
