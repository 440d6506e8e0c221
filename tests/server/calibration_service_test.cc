// GetCalibration / SetCalibration through a real in-process server and the
// client library: a calibration is kept per source and checked field by
// field, and frames stored earlier keep the calibration they were taken
// with (their maps do not move).

#include <cmath>
#include <memory>
#include <optional>
#include <string>

#include "client/terrain_map_client.h"
#include "core/field_error.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "proto/conversions.h"
#include "server/locus_server.h"
#include "tests/server/in_process_server.h"
#include "tests/server/server_test_util.h"
#include "tests/support/status_matchers.h"

namespace locus::server {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;
using ::testing::Optional;
using testing::ParseText;

constexpr char kCalibration[] = R"pb(
  calibration {
    source_id: "test-scanner"
    sensor_in_body {
      translation_m { x: 0.52 y: -0.01 z: 1.48 }
      rotation { w: 0.9 x: 0.0 y: 0.4359 z: 0.0 }
    }
    accuracy_m: 0.024
    fitted_ns: 1700000000000000000
  }
)pb";

class CalibrationServiceTest : public testing::InProcessServerTest {
 protected:
  absl::StatusOr<v1::Calibration> Get(const std::string& source) {
    v1::CalibrationRequest request;
    request.set_source_id(source);
    return client_->GetCalibration(request);
  }
};

TEST_F(CalibrationServiceTest, ASetCalibrationIsKeptPerSource) {
  EXPECT_THAT(Get("test-scanner"), StatusIs(absl::StatusCode::kNotFound));
  absl::StatusOr<v1::Calibration> set =
      client_->SetCalibration(ParseText<v1::SetCalibrationRequest>(kCalibration));
  ASSERT_THAT(set, IsOk());
  absl::StatusOr<v1::Calibration> got = Get("test-scanner");
  ASSERT_THAT(got, IsOk());
  EXPECT_EQ(got->SerializeAsString(), set->SerializeAsString());
  EXPECT_NEAR(got->sensor_in_body().translation_m().z(), 1.48, 1e-12);
  EXPECT_EQ(got->accuracy_m(), 0.024);
  EXPECT_THAT(Get("another"), StatusIs(absl::StatusCode::kNotFound));
}

TEST_F(CalibrationServiceTest, BadCalibrationsAreRefusedNamingTheField) {
  const auto field_of = [&](void (*spoil)(v1::SetCalibrationRequest*)) {
    auto request = ParseText<v1::SetCalibrationRequest>(kCalibration);
    spoil(&request);
    return core::ViolatedField(client_->SetCalibration(request).status());
  };
  EXPECT_THAT(field_of([](auto* r) { r->mutable_calibration()->set_source_id("a/b"); }),
              Optional(std::string("calibration.source_id")));
  EXPECT_THAT(field_of([](auto* r) {
                r->mutable_calibration()->mutable_sensor_in_body()->mutable_rotation()->set_w(5.0);
              }),
              Optional(::testing::StartsWith("calibration.sensor_in_body")));
  EXPECT_THAT(
      field_of([](auto* r) {
        r->mutable_calibration()->mutable_sensor_in_body()->mutable_translation_m()->set_x(500.0);
      }),
      Optional(::testing::StartsWith("calibration.sensor_in_body")));
  EXPECT_THAT(field_of([](auto* r) { r->mutable_calibration()->set_accuracy_m(NAN); }),
              Optional(std::string("calibration.accuracy_m")));
  EXPECT_THAT(field_of([](auto* r) { r->mutable_calibration()->set_fitted_ns(-1); }),
              Optional(std::string("calibration.fitted_ns")));
  EXPECT_THAT(Get("test-scanner"), StatusIs(absl::StatusCode::kNotFound));
}

TEST_F(CalibrationServiceTest, FramesStoredEarlierKeepTheirOwnCalibration) {
  auto stub = v1::TerrainMapService::NewStub(server_->InProcessChannel());
  testing::StreamPlaneWalk(*stub, 2);
  const auto map_bytes = [&] {
    grpc::ClientContext context;
    v1::ElevationMap map;
    EXPECT_TRUE(stub->GetElevationMap(
                        &context, ParseText<v1::MapRequest>(testing::kFrontSquareMapRequest), &map)
                    .ok());
    return map.elevation_m();
  };
  const std::string before = map_bytes();
  ASSERT_THAT(client_->SetCalibration(ParseText<v1::SetCalibrationRequest>(kCalibration)), IsOk());
  EXPECT_EQ(map_bytes(), before);
}

}  // namespace
}  // namespace locus::server
