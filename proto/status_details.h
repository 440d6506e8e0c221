#ifndef LOCUS_PROTO_STATUS_DETAILS_H_
#define LOCUS_PROTO_STATUS_DETAILS_H_

// absl::Status <-> the google.rpc.Status error model (and locus.v1.Status,
// its twin inside messages such as FrameAck). A status that records a
// refused field (core::FieldError) travels with a google.rpc.BadRequest in
// details naming it, so a program can tell which field without parsing the
// message; decoding records it again (core::ViolatedField).

#include <optional>

#include "absl/status/status.h"
#include "absl/time/time.h"
#include "google/rpc/status.pb.h"
#include "locus/v1/geometry.pb.h"

namespace locus::proto {

// Code, message and, for a recorded field, a BadRequest with one
// FieldViolation {field, description: the message after "<field>: "}.
google::rpc::Status StatusToRpcStatus(const absl::Status& status);
void StatusToProto(const absl::Status& status, v1::Status* out);

// `status` recording when its caller should try again (a server that sheds
// load says so): it travels as a google.rpc.RetryInfo in details, and the
// server also sends it as gRPC's grpc-retry-pushback-ms trailer
// (kRetryPushbackMetadataKey), which gRPC's own retry policy honours.
absl::Status WithRetryDelay(absl::Status status, absl::Duration delay);
// The retry delay a status records, if any.
std::optional<absl::Duration> RetryDelayOf(const absl::Status& status);
inline constexpr char kRetryPushbackMetadataKey[] = "grpc-retry-pushback-ms";

// The inverse. A code outside the canonical 0-16 becomes UNKNOWN, the code
// named in the message; the first field violation of a BadRequest in
// details is recorded on the status, and so is a RetryInfo's delay.
absl::Status StatusFromRpcStatus(const google::rpc::Status& status);
absl::Status StatusFromProto(const v1::Status& status);

}  // namespace locus::proto

#endif  // LOCUS_PROTO_STATUS_DETAILS_H_
