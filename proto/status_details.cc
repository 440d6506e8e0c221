#include "proto/status_details.h"

#include <cstdint>
#include <optional>
#include <string>

#include "absl/strings/cord.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "core/field_error.h"
#include "google/rpc/error_details.pb.h"

namespace locus::proto {
namespace {

using Details = google::protobuf::RepeatedPtrField<google::protobuf::Any>;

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
  for (const google::protobuf::Any& detail : message.details()) {
    google::rpc::BadRequest bad_request;
    if (!detail.UnpackTo(&bad_request) || bad_request.field_violations().empty()) continue;
    status.SetPayload(core::kFieldViolationPayloadUrl,
                      absl::Cord(bad_request.field_violations(0).field()));
    break;
  }
  return status;
}

}  // namespace

google::rpc::Status StatusToRpcStatus(const absl::Status& status) {
  google::rpc::Status out;
  ToMessage(status, &out);
  return out;
}

void StatusToProto(const absl::Status& status, v1::Status* out) { ToMessage(status, out); }

absl::Status StatusFromRpcStatus(const google::rpc::Status& status) { return FromMessage(status); }

absl::Status StatusFromProto(const v1::Status& status) { return FromMessage(status); }

}  // namespace locus::proto
