#include "client/status_conversion.h"

#include <string>

#include "absl/strings/str_cat.h"

namespace locus::client {
namespace {

constexpr int kMaxCanonicalCode = static_cast<int>(absl::StatusCode::kUnauthenticated);

}  // namespace

absl::Status FromGrpcStatus(const grpc::Status& status) {
  if (status.ok()) return absl::OkStatus();
  const int code = static_cast<int>(status.error_code());
  if (code < 0 || code > kMaxCanonicalCode) {
    return absl::UnknownError(
        absl::StrCat("non-canonical gRPC status code ", code, ": ", status.error_message()));
  }
  return absl::Status(static_cast<absl::StatusCode>(code), status.error_message());
}

absl::Status FromGrpcStatus(const grpc::Status& status, std::string_view context) {
  absl::Status converted = FromGrpcStatus(status);
  if (converted.ok() || context.empty()) return converted;
  return absl::Status(
      converted.code(),
      absl::StrCat(absl::string_view(context.data(), context.size()), ": ", converted.message()));
}

}  // namespace locus::client
