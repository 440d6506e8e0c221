#include "client/status_conversion.h"

#include "absl/status/status.h"
#include "core/field_error.h"
#include "gmock/gmock.h"
#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"
#include "grpcpp/support/status.h"
#include "gtest/gtest.h"
#include "tests/support/status_matchers.h"

namespace locus::client {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;

TEST(StatusConversion, OkIsOk) { EXPECT_THAT(FromGrpcStatus(grpc::Status::OK), IsOk()); }

TEST(StatusConversion, EveryCanonicalCodeKeepsCodeAndMessage) {
  for (int code = 1; code <= 16; ++code) {
    const grpc::Status grpc_status(static_cast<grpc::StatusCode>(code), "polygon: 2 vertices");
    const absl::Status status = FromGrpcStatus(grpc_status);
    EXPECT_EQ(static_cast<int>(status.code()), code);
    EXPECT_EQ(status.message(), "polygon: 2 vertices");
  }
}

TEST(StatusConversion, NamedCodesMatch) {
  EXPECT_THAT(FromGrpcStatus(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "resolution_m")),
              StatusIs(absl::StatusCode::kInvalidArgument, "resolution_m"));
  EXPECT_THAT(FromGrpcStatus(grpc::Status(grpc::StatusCode::UNAVAILABLE, "down")),
              StatusIs(absl::StatusCode::kUnavailable, "down"));
  EXPECT_THAT(FromGrpcStatus(grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED, "late")),
              StatusIs(absl::StatusCode::kDeadlineExceeded, "late"));
}

TEST(StatusConversion, ContextPrefixesTheMessageAndKeepsTheCode) {
  EXPECT_THAT(FromGrpcStatus(grpc::Status(grpc::StatusCode::FAILED_PRECONDITION, "no frame stored"),
                             "GetElevationMap"),
              StatusIs(absl::StatusCode::kFailedPrecondition, "GetElevationMap: no frame stored"));
  EXPECT_THAT(FromGrpcStatus(grpc::Status::OK, "GetElevationMap"), IsOk());
}

TEST(StatusConversion, ContextIsNotRepeatedWhenTheMessageStartsWithIt) {
  const grpc::Status status(grpc::StatusCode::PERMISSION_DENIED, "GetStats: needs role read");
  EXPECT_THAT(FromGrpcStatus(status, "GetStats"),
              StatusIs(absl::StatusCode::kPermissionDenied, "GetStats: needs role read"));
}

TEST(StatusConversion, NonCanonicalCodeBecomesUnknownNamingIt) {
  // 20: no canonical code, yet inside grpc::StatusCode's range of values (-32..31),
  // so the cast is defined (42 was not: UBSan, invalid enum load).
  EXPECT_THAT(FromGrpcStatus(grpc::Status(static_cast<grpc::StatusCode>(20), "odd")),
              StatusIs(absl::StatusCode::kUnknown,
                       ::testing::AllOf(::testing::HasSubstr("20"), ::testing::HasSubstr("odd"))));
}

// What locus-server sends for a refused field (server/status_conversion.cc).
grpc::Status RefusedField(const std::string& field, const std::string& description) {
  google::rpc::BadRequest bad_request;
  auto* violation = bad_request.add_field_violations();
  violation->set_field(field);
  violation->set_description(description);
  google::rpc::Status details;
  details.set_code(3);
  details.set_message(field + ": " + description);
  details.add_details()->PackFrom(bad_request);
  return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, details.message(),
                      details.SerializeAsString());
}

TEST(StatusConversion, BadRequestDetailsRecordTheRefusedField) {
  const absl::Status status = FromGrpcStatus(RefusedField("polygon[2]", "not finite"));
  EXPECT_THAT(status, StatusIs(absl::StatusCode::kInvalidArgument, "polygon[2]: not finite"));
  EXPECT_THAT(core::ViolatedField(status), ::testing::Optional(std::string("polygon[2]")));
  const absl::Status with_context =
      FromGrpcStatus(RefusedField("resolution_m", "too small"), "GetElevationMap");
  EXPECT_THAT(with_context, StatusIs(absl::StatusCode::kInvalidArgument,
                                     "GetElevationMap: resolution_m: too small"));
  EXPECT_THAT(core::ViolatedField(with_context), ::testing::Optional(std::string("resolution_m")));
}

TEST(StatusConversion, MissingOrGarbledDetailsRecordNoField) {
  EXPECT_EQ(core::ViolatedField(
                FromGrpcStatus(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "band: bad"))),
            std::nullopt);
  const absl::Status garbled =
      FromGrpcStatus(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "band: bad", "\xff\x01"));
  EXPECT_THAT(garbled, StatusIs(absl::StatusCode::kInvalidArgument, "band: bad"));
  EXPECT_EQ(core::ViolatedField(garbled), std::nullopt);
}

}  // namespace
}  // namespace locus::client
