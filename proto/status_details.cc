#include "proto/status_details.h"

#include <cstdint>
#include <optional>
#include <string>

#include "absl/strings/cord.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "core/field_error.h"
#include "google/rpc/error_details.pb.h"

namespace locus::proto {
namespace {

using Details = google::protobuf::RepeatedPtrField<google::protobuf::Any>;

// The payload under which a status records its retry delay, in
// milliseconds as decimal text.
constexpr absl::string_view kRetryDelayPayloadUrl = "locus.v1/retry-delay-ms";

void AddRetryInfo(const absl::Status& status, Details* details) {
  const std::optional<absl::Duration> delay = RetryDelayOf(status);
  if (!delay) return;
  google::rpc::RetryInfo retry;
  const int64_t ms = absl::ToInt64Milliseconds(*delay);
  retry.mutable_retry_delay()->set_seconds(ms / 1000);
  retry.mutable_retry_delay()->set_nanos(static_cast<int32_t>(ms % 1000) * 1'000'000);
  details->Add()->PackFrom(retry);
}

void AddFieldViolation(const absl::Status& status, Details* details) {
  const std::optional<std::string> field = core::ViolatedField(status);
  if (!field) return;
  absl::string_view description = status.message();
  const std::string prefix = absl::StrCat(*field, ": ");
  if (absl::StartsWith(description, prefix)) description.remove_prefix(prefix.size());
  google::rpc::BadRequest bad_request;
  google::rpc::BadRequest::FieldViolation* violation = bad_request.add_field_violations();
  violation->set_field(*field);
  violation->set_description(std::string(description));
  details->Add()->PackFrom(bad_request);
}

// Both status messages have code, message and details.
template <typename StatusMessage>
void ToMessage(const absl::Status& status, StatusMessage* out) {
  out->Clear();
  out->set_code(static_cast<int32_t>(status.code()));
  out->set_message(std::string(status.message()));
  AddFieldViolation(status, out->mutable_details());
  AddRetryInfo(status, out->mutable_details());
}

template <typename StatusMessage>
absl::Status FromMessage(const StatusMessage& message) {
  const int32_t code = message.code();
  if (code == 0) return absl::OkStatus();
  // Canonical codes are 0 (OK) to 16 (UNAUTHENTICATED), the same as gRPC's.
  if (code < 0 || code > static_cast<int32_t>(absl::StatusCode::kUnauthenticated)) {
    return absl::UnknownError(absl::StrCat("unknown status code ", code, ": ", message.message()));
  }
  absl::Status status(static_cast<absl::StatusCode>(code), message.message());
  bool field_found = false;
  for (const google::protobuf::Any& detail : message.details()) {
    google::rpc::BadRequest bad_request;
    google::rpc::RetryInfo retry;
    if (!field_found && detail.UnpackTo(&bad_request) && !bad_request.field_violations().empty()) {
      status.SetPayload(core::kFieldViolationPayloadUrl,
                        absl::Cord(bad_request.field_violations(0).field()));
      field_found = true;
    } else if (detail.UnpackTo(&retry)) {
      status =
          WithRetryDelay(std::move(status), absl::Seconds(retry.retry_delay().seconds()) +
                                                absl::Nanoseconds(retry.retry_delay().nanos()));
    }
  }
  return status;
}

}  // namespace

absl::Status WithRetryDelay(absl::Status status, absl::Duration delay) {
  if (status.ok()) return status;
  status.SetPayload(kRetryDelayPayloadUrl,
                    absl::Cord(absl::StrCat(absl::ToInt64Milliseconds(delay))));
  return status;
}

std::optional<absl::Duration> RetryDelayOf(const absl::Status& status) {
  const auto payload = status.GetPayload(kRetryDelayPayloadUrl);
  int64_t ms = 0;
  if (!payload || !absl::SimpleAtoi(std::string(*payload), &ms)) return std::nullopt;
  return absl::Milliseconds(ms);
}

google::rpc::Status StatusToRpcStatus(const absl::Status& status) {
  google::rpc::Status out;
  ToMessage(status, &out);
  return out;
}

void StatusToProto(const absl::Status& status, v1::Status* out) { ToMessage(status, out); }

absl::Status StatusFromRpcStatus(const google::rpc::Status& status) { return FromMessage(status); }

absl::Status StatusFromProto(const v1::Status& status) { return FromMessage(status); }

}  // namespace locus::proto
