#ifndef LOCUS_SERVER_OBSERVABILITY_CALL_OBSERVER_H_
#define LOCUS_SERVER_OBSERVABILITY_CALL_OBSERVER_H_

#include <memory>
#include <string>

#include "absl/strings/string_view.h"
#include "grpcpp/support/server_interceptor.h"
#include "server/observability/rpc_metrics.h"

namespace locus::server::observability {

// Metadata key of a call's request id, both ways: a client may send one
// (1 to 64 characters of [A-Za-z0-9._:-]) to find its call in the log;
// otherwise the server makes one up. Either way the server sends it back in
// the initial metadata (in the trailing metadata of a call that fails before
// any reply).
inline constexpr char kRequestIdKey[] = "x-request-id";

// A gRPC server interceptor factory, installed before any other (auth
// included), that sees every call: it gives each a request id, counts it in
// `metrics` (started, in flight, finished by status code, duration) and logs
// one "rpc" line when its status is sent: request_id, method, code, ms, peer,
// and the status message when not OK (UNAUTHENTICATED and PERMISSION_DENIED
// calls: at most 10 lines a second per code, the rest counted in one
// rpc_suppressed line before the next). Health checks log at debug level (load
// balancers probe often), the rest at info; no metadata (tokens) and no
// message (frames) is logged. `metrics` must outlive the server.
std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface> NewCallObserverFactory(
    RpcMetrics* metrics);

// The id a client's x-request-id names, when it is one (see kRequestIdKey);
// otherwise a fresh random one (16 hex digits).
std::string RequestIdFor(absl::string_view from_client);

}  // namespace locus::server::observability

#endif  // LOCUS_SERVER_OBSERVABILITY_CALL_OBSERVER_H_
