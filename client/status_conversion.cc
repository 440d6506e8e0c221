#include "client/status_conversion.h"

#include <optional>
#include <string>
#include <utility>

#include "absl/strings/cord.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "core/field_error.h"
#include "proto/status_details.h"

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
  absl::Status converted(static_cast<absl::StatusCode>(code), status.error_message());
  google::rpc::Status details;
  if (!status.error_details().empty() && details.ParseFromString(status.error_details())) {
    const absl::Status decoded = proto::StatusFromRpcStatus(details);
    const std::optional<std::string> field = core::ViolatedField(decoded);
    if (field) converted.SetPayload(core::kFieldViolationPayloadUrl, absl::Cord(*field));
    if (const std::optional<absl::Duration> delay = proto::RetryDelayOf(decoded)) {
      converted = proto::WithRetryDelay(std::move(converted), *delay);
    }
  }
  return converted;
}

absl::Status FromGrpcStatus(const grpc::Status& status, std::string_view context) {
  absl::Status converted = FromGrpcStatus(status);
  if (converted.ok() || context.empty()) return converted;
  // The server's message may name the method already.
  if (absl::StartsWith(converted.message(),
                       absl::StrCat(absl::string_view(context.data(), context.size()), ": "))) {
    return converted;
  }
  absl::Status with_context(
      converted.code(),
      absl::StrCat(absl::string_view(context.data(), context.size()), ": ", converted.message()));
  const std::optional<std::string> field = core::ViolatedField(converted);
  if (field) with_context.SetPayload(core::kFieldViolationPayloadUrl, absl::Cord(*field));
  if (const std::optional<absl::Duration> delay = proto::RetryDelayOf(converted)) {
    with_context = proto::WithRetryDelay(std::move(with_context), *delay);
  }
  return with_context;
}

}  // namespace locus::client
