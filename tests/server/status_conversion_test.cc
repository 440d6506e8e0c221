#include "server/status_conversion.h"

#include "absl/status/status.h"
#include "core/field_error.h"
#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"
#include "gtest/gtest.h"

namespace locus::server {
namespace {

TEST(ToGrpcStatusTest, OkIsOk) { EXPECT_TRUE(ToGrpcStatus(absl::OkStatus()).ok()); }

TEST(ToGrpcStatusTest, KeepsEveryCanonicalCodeAndTheMessage) {
  for (int code = 1; code <= 16; ++code) {
    const absl::Status status(static_cast<absl::StatusCode>(code), "polygon: too few vertices");
    const grpc::Status converted = ToGrpcStatus(status);
    EXPECT_EQ(static_cast<int>(converted.error_code()), code);
    EXPECT_EQ(converted.error_message(), "polygon: too few vertices");
  }
}

TEST(ToGrpcStatusTest, RefusedFieldTravelsAsBadRequestDetails) {
  const grpc::Status converted =
      ToGrpcStatus(core::FieldError("band", "min_m and max_m must be within +-1e+06 m"));
  EXPECT_EQ(converted.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(converted.error_message(), "band: min_m and max_m must be within +-1e+06 m");
  google::rpc::Status details;
  ASSERT_TRUE(details.ParseFromString(converted.error_details()));
  EXPECT_EQ(details.code(), 3);
  EXPECT_EQ(details.message(), converted.error_message());
  ASSERT_EQ(details.details_size(), 1);
  google::rpc::BadRequest bad_request;
  ASSERT_TRUE(details.details(0).UnpackTo(&bad_request));
  ASSERT_EQ(bad_request.field_violations_size(), 1);
  EXPECT_EQ(bad_request.field_violations(0).field(), "band");
  EXPECT_EQ(bad_request.field_violations(0).description(),
            "min_m and max_m must be within +-1e+06 m");
}

TEST(ToGrpcStatusTest, StatusWithoutAFieldHasNoDetails) {
  EXPECT_TRUE(ToGrpcStatus(absl::InvalidArgumentError("bad")).error_details().empty());
}

}  // namespace
}  // namespace locus::server
