#ifndef LOCUS_SERVER_STATUS_CONVERSION_H_
#define LOCUS_SERVER_STATUS_CONVERSION_H_

// The one place in the server that turns an absl::Status into a
// grpc::Status. Abseil's canonical codes equal gRPC's, so the code is kept
// and the message (which names the offending field) passes through; a
// status that records its refused field (core::FieldError) also carries the
// binary details: a serialised google.rpc.Status with a google.rpc.BadRequest
// naming the field, and one that records a retry delay a google.rpc.RetryInfo
// (proto/status_details.h).

#include "absl/status/status.h"
#include "grpcpp/support/status.h"

namespace locus::server {

// OK maps to grpc::Status::OK; any other code keeps its value and message,
// with details as above for a refused field.
grpc::Status ToGrpcStatus(const absl::Status& status);

}  // namespace locus::server

#endif  // LOCUS_SERVER_STATUS_CONVERSION_H_
