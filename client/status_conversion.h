#ifndef LOCUS_CLIENT_STATUS_CONVERSION_H_
#define LOCUS_CLIENT_STATUS_CONVERSION_H_

// The one client-side place that converts grpc::Status to absl::Status.
// gRPC's and Abseil's canonical codes have the same numeric values, so the
// conversion keeps the code and the message. From gRPC's binary error
// details (a serialised google.rpc.Status) the field a google.rpc.BadRequest
// names is recorded on the status: core::ViolatedField reads it; so is the
// delay of a google.rpc.RetryInfo (a server shedding load): proto::RetryDelayOf.

#include <string_view>

#include "absl/status/status.h"
#include "grpcpp/support/status.h"

namespace locus::client {

// Same code, same message, the refused field and the retry delay recorded
// (see above). An
// out-of-range code becomes UNKNOWN with the original code named in the
// message.
absl::Status FromGrpcStatus(const grpc::Status& status);

// Like FromGrpcStatus, with `context` (e.g. "GetElevationMap") prefixed to a
// non-OK message: "GetElevationMap: <message>". The code and the recorded
// field are unchanged.
absl::Status FromGrpcStatus(const grpc::Status& status, std::string_view context);

}  // namespace locus::client

#endif  // LOCUS_CLIENT_STATUS_CONVERSION_H_
