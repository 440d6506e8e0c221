#include "server/status_conversion.h"

#include <string>

#include "core/field_error.h"
#include "proto/status_details.h"

namespace locus::server {

// The codes are numerically equal; keep the compiler honest about it.
static_assert(static_cast<int>(absl::StatusCode::kInvalidArgument) ==
              static_cast<int>(grpc::StatusCode::INVALID_ARGUMENT));
static_assert(static_cast<int>(absl::StatusCode::kResourceExhausted) ==
              static_cast<int>(grpc::StatusCode::RESOURCE_EXHAUSTED));
static_assert(static_cast<int>(absl::StatusCode::kUnauthenticated) ==
              static_cast<int>(grpc::StatusCode::UNAUTHENTICATED));

grpc::Status ToGrpcStatus(const absl::Status& status) {
  if (status.ok()) return grpc::Status::OK;
  const auto code = static_cast<grpc::StatusCode>(status.code());
  std::string message(status.message());
  if (!core::ViolatedField(status) && !proto::RetryDelayOf(status)) {
    return grpc::Status(code, message);
  }
  return grpc::Status(code, message, proto::StatusToRpcStatus(status).SerializeAsString());
}

}  // namespace locus::server
