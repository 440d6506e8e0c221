#ifndef LOCUS_SERVER_INTERNAL_CALL_CANCELLATION_H_
#define LOCUS_SERVER_INTERNAL_CALL_CANCELLATION_H_

#include <functional>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "grpcpp/grpcpp.h"

namespace locus::server::internal {

// The check a map computed for a gRPC call polls between tiles
// (core::LocusSolverOptions::cancellation), so a map nobody waits for any
// more stops within a few milliseconds and frees its worker:
// DEADLINE_EXCEEDED once the call's deadline has passed, CANCELLED once the
// client cancelled the call or went away, OK otherwise. Thread-safe and
// cheap (a clock read and an atomic load). `context` must outlive every use
// (it does until the call is finished); `method` names the call in the
// status.
std::function<absl::Status()> CallCancellation(const grpc::CallbackServerContext* context,
                                               absl::string_view method);

}  // namespace locus::server::internal

#endif  // LOCUS_SERVER_INTERNAL_CALL_CANCELLATION_H_
