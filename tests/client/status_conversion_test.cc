#include "client/status_conversion.h"

#include "absl/status/status.h"
#include "gmock/gmock.h"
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

TEST(StatusConversion, NonCanonicalCodeBecomesUnknownNamingIt) {
  EXPECT_THAT(FromGrpcStatus(grpc::Status(static_cast<grpc::StatusCode>(42), "odd")),
              StatusIs(absl::StatusCode::kUnknown,
                       ::testing::AllOf(::testing::HasSubstr("42"), ::testing::HasSubstr("odd"))));
}

}  // namespace
}  // namespace locus::client
