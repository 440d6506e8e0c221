// A refused field travels as data, not only as text: over a real in-process
// server, a bad frame's ack and a bad map request's gRPC status carry a
// google.rpc.BadRequest naming the field, and the client library records
// that field on the absl::Status it returns (core::ViolatedField).

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "client/frame_uploader.h"
#include "client/terrain_map_client.h"
#include "core/field_error.h"
#include "gmock/gmock.h"
#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "locus/v1/terrain_map_service.grpc.pb.h"
#include "server/locus_server.h"
#include "tests/server/server_test_util.h"
#include "tests/server/test_frames.h"
#include "tests/support/status_matchers.h"

namespace locus::server {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;
using ::testing::HasSubstr;
using testing::kFrontSquareMapRequest;
using testing::MakePlaneFrameProto;
using ::testing::Optional;
using testing::ParseText;
using ::testing::StartsWith;

class FieldViolationDetailsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ServerOptions options;
    options.listen_address = "";
    options.store_spec = "memory";
    absl::StatusOr<std::unique_ptr<LocusServer>> server = LocusServer::Start(options);
    ASSERT_THAT(server, IsOk());
    server_ = *std::move(server);
    stub_ = v1::TerrainMapService::NewStub(server_->InProcessChannel());
  }

  std::unique_ptr<LocusServer> server_;
  std::unique_ptr<v1::TerrainMapService::Stub> stub_;
};

// The one field violation of a BadRequest in `details`.
template <typename Details>
std::optional<google::rpc::BadRequest::FieldViolation> OnlyViolation(const Details& details) {
  if (details.size() != 1) return std::nullopt;
  google::rpc::BadRequest bad_request;
  if (!details[0].UnpackTo(&bad_request) || bad_request.field_violations_size() != 1) {
    return std::nullopt;
  }
  return bad_request.field_violations(0);
}

TEST_F(FieldViolationDetailsTest, RefusedFrameAckCarriesTheField) {
  v1::Frame frame = MakePlaneFrameProto();
  frame.mutable_range_conversion()->set_range_stddev_m(1e300);
  const testing::StreamResult result = testing::StreamAll(*stub_, {frame});
  ASSERT_TRUE(result.status.ok()) << result.status.error_message();
  ASSERT_EQ(result.acks.size(), 1u);
  const v1::Status& refused = result.acks[0].status();
  EXPECT_EQ(refused.code(), static_cast<int>(absl::StatusCode::kInvalidArgument));
  EXPECT_THAT(refused.message(), StartsWith("range_conversion.range_stddev_m: must be in [0, 10]"));
  const auto violation = OnlyViolation(refused.details());
  ASSERT_TRUE(violation.has_value());
  EXPECT_EQ(violation->field(), "range_conversion.range_stddev_m");
  EXPECT_THAT(violation->description(), StartsWith("must be in [0, 10] m, got 1e+300"));
}

TEST_F(FieldViolationDetailsTest, FrameFromBeyondTheServersClockCarriesTheField) {
  constexpr int64_t kTenYearsNs = int64_t{10} * 365 * 24 * 3600 * 1'000'000'000;
  v1::Frame frame = MakePlaneFrameProto();
  frame.set_acquired_ns(absl::ToUnixNanos(absl::Now()) + kTenYearsNs);
  const testing::StreamResult result = testing::StreamAll(*stub_, {frame});
  ASSERT_TRUE(result.status.ok()) << result.status.error_message();
  ASSERT_EQ(result.acks.size(), 1u);
  const v1::Status& refused = result.acks[0].status();
  EXPECT_EQ(refused.code(), static_cast<int>(absl::StatusCode::kInvalidArgument));
  EXPECT_THAT(refused.message(), StartsWith("acquired_ns: "));
  const auto violation = OnlyViolation(refused.details());
  ASSERT_TRUE(violation.has_value());
  EXPECT_EQ(violation->field(), "acquired_ns");
  EXPECT_THAT(violation->description(), HasSubstr("ahead of the server's clock"));
  EXPECT_THAT(violation->description(), HasSubstr("--max_clock_ahead_s"));
}

TEST_F(FieldViolationDetailsTest, ClientUploaderReturnsTheRefusedField) {
  absl::StatusOr<std::unique_ptr<client::FrameUploader>> uploader =
      client::FrameUploader::Open(server_->InProcessChannel());
  ASSERT_THAT(uploader, IsOk());
  v1::Frame frame = MakePlaneFrameProto();
  frame.set_source_id("../../etc/passwd");
  const absl::StatusOr<v1::FrameAck> ack = (*uploader)->SendAndWait(frame);
  EXPECT_THAT(ack, StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("source_id: ")));
  EXPECT_THAT(core::ViolatedField(ack.status()), Optional(std::string("source_id")));
  EXPECT_THAT((*uploader)->SendAndWait(MakePlaneFrameProto()), IsOk());
  EXPECT_THAT((*uploader)->Close(), IsOk());
}

TEST_F(FieldViolationDetailsTest, RefusedMapRequestStatusCarriesTheField) {
  v1::MapRequest request = ParseText<v1::MapRequest>(kFrontSquareMapRequest);
  request.mutable_band()->set_min_m(-1e300);
  request.mutable_band()->set_max_m(1.0);
  grpc::ClientContext context;
  v1::ElevationMap map;
  const grpc::Status status = stub_->GetElevationMap(&context, request, &map);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), StartsWith("band: "));
  google::rpc::Status details;
  ASSERT_TRUE(details.ParseFromString(status.error_details()));
  EXPECT_EQ(details.code(), static_cast<int>(grpc::StatusCode::INVALID_ARGUMENT));
  EXPECT_EQ(details.message(), status.error_message());
  const auto violation = OnlyViolation(details.details());
  ASSERT_TRUE(violation.has_value());
  EXPECT_EQ(violation->field(), "band");
  EXPECT_THAT(violation->description(), HasSubstr("-1e+300"));
}

TEST_F(FieldViolationDetailsTest, ClientLibraryReturnsTheRefusedMapRequestField) {
  client::TerrainMapClient client(server_->InProcessChannel());
  v1::MapRequest request = ParseText<v1::MapRequest>(kFrontSquareMapRequest);
  request.set_resolution_m(1e-6);
  const auto reply = client.GetElevationMap(request, absl::Seconds(30));
  EXPECT_THAT(reply,
              StatusIs(absl::StatusCode::kInvalidArgument,
                       StartsWith("GetElevationMap: resolution_m: must be in [0.001, 100]")));
  EXPECT_THAT(core::ViolatedField(reply.status()), Optional(std::string("resolution_m")));
}

TEST_F(FieldViolationDetailsTest, StatusWithoutAFieldCarriesNoDetails) {
  v1::MapRequest request = ParseText<v1::MapRequest>(kFrontSquareMapRequest);
  request.set_reference_frame(v1::REFERENCE_FRAME_BODY_CURRENT);  // no frame stored yet
  grpc::ClientContext context;
  v1::ElevationMap map;
  const grpc::Status status = stub_->GetElevationMap(&context, request, &map);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_TRUE(status.error_details().empty());
}

}  // namespace
}  // namespace locus::server
