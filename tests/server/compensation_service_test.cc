// Closed-loop elevation compensation through a real in-process server and
// the client library: frames of a flat ground plane, feet that stand 8 cm
// above what the frames measure (a scanner whose ranges read long), and
// the controller's correction in the maps built afterwards.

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
#include "tests/server/test_frames.h"
#include "tests/support/status_matchers.h"

namespace locus::server {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;
using ::testing::HasSubstr;
using ::testing::Optional;
using testing::ParseText;

constexpr char kSource[] = "test-scanner";
// The feet stand this far above the ground plane the frames see.
constexpr double kMapTooLowM = 0.08;

class CompensationServiceTest : public testing::InProcessServerTest {
 protected:
  void SetUp() override {
    InProcessServerTest::SetUp();
    auto stub = v1::TerrainMapService::NewStub(server_->InProcessChannel());
    testing::StreamPlaneWalk(*stub, 3);
  }

  // Four feet 2-3 m ahead of the body, in view of the frames.
  static v1::ReportFootContactsRequest Step(uint64_t step) {
    v1::ReportFootContactsRequest request;
    request.set_source_id(kSource);
    request.set_step(step);
    for (double x : {2.2, 2.8}) {
      for (double y : {-0.4, 0.4}) {
        v1::Vector3* foot = request.add_contacts()->mutable_foot_in_world_m();
        foot->set_x(x);
        foot->set_y(y);
        foot->set_z(kMapTooLowM);
      }
    }
    return request;
  }

  v1::ConfigureCompensationRequest Configure(const std::string& text) {
    auto request = ParseText<v1::ConfigureCompensationRequest>(text);
    request.set_source_id(kSource);
    return request;
  }

  // The mean KNOWN elevation of the front square (the feet's ground), and
  // the map's statistics.
  double MapElevationUnderTheFeet(v1::MapStatistics* stats) {
    auto stub = v1::TerrainMapService::NewStub(server_->InProcessChannel());
    grpc::ClientContext context;
    v1::ElevationMap reply;
    const grpc::Status status = stub->GetElevationMap(
        &context, ParseText<v1::MapRequest>(testing::kFrontSquareMapRequest), &reply);
    EXPECT_TRUE(status.ok()) << status.error_message();
    *stats = reply.stats();
    absl::StatusOr<core::ElevationMap> map = proto::ElevationMapFromProto(reply);
    EXPECT_THAT(map, IsOk());
    if (!map.ok()) return NAN;
    double sum = 0.0;
    int known = 0;
    for (std::size_t i = 0; i < map->label.size(); ++i) {
      if (map->LabelAt(i) != core::CellLabel::kKnown) continue;
      sum += map->elevation_m[i];
      ++known;
    }
    return known > 0 ? sum / known : NAN;
  }
};

TEST_F(CompensationServiceTest, OpenLoopMeasuresTheErrorOfEveryFootAndCorrectsNothing) {
  absl::StatusOr<v1::ReportFootContactsResponse> reply = client_->ReportFootContacts(Step(1));
  ASSERT_THAT(reply, IsOk());
  EXPECT_EQ(reply->accepted(), 4u);
  ASSERT_EQ(reply->elevation_error_m_size(), 4);
  for (double error : reply->elevation_error_m()) EXPECT_NEAR(error, kMapTooLowM, 0.005);
  EXPECT_NEAR(reply->step_error_m(), kMapTooLowM, 0.005);
  EXPECT_EQ(reply->delta_z_m(), 0.0);

  absl::StatusOr<v1::Compensation> state =
      client_->GetCompensation(ParseText<v1::CompensationRequest>("source_id: 'test-scanner'"));
  ASSERT_THAT(state, IsOk());
  EXPECT_FALSE(state->enabled());
  EXPECT_EQ(state->gain_proportional(), 0.1);
  EXPECT_EQ(state->steps(), 1u);
  EXPECT_EQ(state->last_step(), 1u);
  ASSERT_EQ(state->history_size(), 1);
  EXPECT_NEAR(state->history(0).error_m(), kMapTooLowM, 0.005);
}

TEST_F(CompensationServiceTest, ClosedLoopRaisesTheMapsUntilTheFeetAgree) {
  v1::MapStatistics stats;
  const double before = MapElevationUnderTheFeet(&stats);
  EXPECT_NEAR(before, 0.0, 0.005);
  EXPECT_EQ(stats.delta_z_m(), 0.0);

  ASSERT_THAT(client_->ConfigureCompensation(Configure("enabled: true")), IsOk());
  double last_error = NAN;
  for (uint64_t step = 1; step <= 60; ++step) {
    absl::StatusOr<v1::ReportFootContactsResponse> reply = client_->ReportFootContacts(Step(step));
    ASSERT_THAT(reply, IsOk());
    last_error = reply->step_error_m();
  }
  // The errors are measured on maps that carry the correction: they vanish.
  EXPECT_LT(std::abs(last_error), 0.003);
  const double after = MapElevationUnderTheFeet(&stats);
  EXPECT_NEAR(after, kMapTooLowM, 0.005);
  EXPECT_NEAR(stats.delta_z_m(), kMapTooLowM, 0.005);
  ASSERT_EQ(stats.corrections_size(), 1);
  EXPECT_EQ(stats.corrections(0).source_id(), kSource);
  EXPECT_EQ(stats.corrections(0).delta_z_m(), stats.delta_z_m());

  // Open loop again: the maps are as measured, the controller keeps its state.
  absl::StatusOr<v1::Compensation> open =
      client_->ConfigureCompensation(Configure("enabled: false"));
  ASSERT_THAT(open, IsOk());
  EXPECT_EQ(open->delta_z_m(), 0.0);
  EXPECT_NEAR(MapElevationUnderTheFeet(&stats), 0.0, 0.005);
  EXPECT_EQ(stats.delta_z_m(), 0.0);
}

TEST_F(CompensationServiceTest, GainsAreSetAndAResetForgetsTheHistory) {
  ASSERT_THAT(client_->ReportFootContacts(Step(1)), IsOk());
  absl::StatusOr<v1::Compensation> state = client_->ConfigureCompensation(
      Configure("gain_proportional: 0.3 gain_integral: 0.05 reset: true"));
  ASSERT_THAT(state, IsOk());
  EXPECT_EQ(state->gain_proportional(), 0.3);
  EXPECT_EQ(state->gain_integral(), 0.05);
  EXPECT_EQ(state->steps(), 0u);
  // After the reset step 1 is new again.
  EXPECT_THAT(client_->ReportFootContacts(Step(1)), IsOk());
  // Unset gains are kept.
  state = client_->ConfigureCompensation(Configure("gain_integral: 0.2"));
  ASSERT_THAT(state, IsOk());
  EXPECT_EQ(state->gain_proportional(), 0.3);
  EXPECT_EQ(state->gain_integral(), 0.2);
}

TEST_F(CompensationServiceTest, AStepIsCountedOnce) {
  ASSERT_THAT(client_->ReportFootContacts(Step(5)), IsOk());
  EXPECT_THAT(client_->ReportFootContacts(Step(5)),
              StatusIs(absl::StatusCode::kFailedPrecondition, HasSubstr("step: 5")));
  EXPECT_THAT(client_->ReportFootContacts(Step(4)),
              StatusIs(absl::StatusCode::kFailedPrecondition));
  EXPECT_THAT(client_->ReportFootContacts(Step(6)), IsOk());
}

TEST_F(CompensationServiceTest, FeetWhereNoFrameLooksHaveNoError) {
  v1::ReportFootContactsRequest request = Step(1);
  request.mutable_contacts(0)->mutable_foot_in_world_m()->set_x(100.0);
  absl::StatusOr<v1::ReportFootContactsResponse> reply = client_->ReportFootContacts(request);
  ASSERT_THAT(reply, IsOk());
  EXPECT_EQ(reply->accepted(), 3u);
  EXPECT_TRUE(std::isnan(reply->elevation_error_m(0)));
  EXPECT_NEAR(reply->step_error_m(), kMapTooLowM, 0.005);
}

TEST_F(CompensationServiceTest, BadInputIsRefusedNamingTheField) {
  const auto field_of = [](const absl::Status& status) { return core::ViolatedField(status); };
  v1::ReportFootContactsRequest request = Step(1);
  request.mutable_contacts(2)->mutable_foot_in_world_m()->set_z(NAN);
  absl::StatusOr<v1::ReportFootContactsResponse> refused = client_->ReportFootContacts(request);
  EXPECT_THAT(refused, StatusIs(absl::StatusCode::kInvalidArgument));
  EXPECT_THAT(field_of(refused.status()), Optional(std::string("contacts[2].foot_in_world_m.z")));

  request = Step(1);
  request.mutable_contacts(0)->mutable_foot_in_world_m()->set_x(INFINITY);
  EXPECT_THAT(field_of(client_->ReportFootContacts(request).status()),
              Optional(std::string("contacts[0].foot_in_world_m.x")));
  request = Step(0);
  EXPECT_THAT(field_of(client_->ReportFootContacts(request).status()),
              Optional(std::string("step")));
  request = Step(1);
  request.clear_contacts();
  EXPECT_THAT(field_of(client_->ReportFootContacts(request).status()),
              Optional(std::string("contacts")));
  request = Step(1);
  request.set_source_id("../etc");
  EXPECT_THAT(field_of(client_->ReportFootContacts(request).status()),
              Optional(std::string("source_id")));

  for (const char* text :
       {"gain_proportional: -0.1", "gain_proportional: nan", "gain_proportional: 1e9"}) {
    EXPECT_THAT(field_of(client_->ConfigureCompensation(Configure(text)).status()),
                Optional(std::string("gain_proportional")))
        << text;
  }
  EXPECT_THAT(field_of(client_->ConfigureCompensation(Configure("gain_integral: inf")).status()),
              Optional(std::string("gain_integral")));
  // Each within range, together an unstable loop.
  absl::StatusOr<v1::Compensation> unstable =
      client_->ConfigureCompensation(Configure("gain_proportional: 0.9 gain_integral: 0.5"));
  EXPECT_THAT(unstable, StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("unstable")));
  EXPECT_THAT(field_of(unstable.status()), Optional(std::string("gain_integral")));
  EXPECT_THAT(field_of(client_->GetCompensation(v1::CompensationRequest()).status()),
              Optional(std::string("source_id")));
  // Nothing refused changed the controller.
  absl::StatusOr<v1::Compensation> state =
      client_->GetCompensation(ParseText<v1::CompensationRequest>("source_id: 'test-scanner'"));
  ASSERT_THAT(state, IsOk());
  EXPECT_EQ(state->gain_proportional(), 0.1);
  EXPECT_EQ(state->steps(), 0u);
}

TEST_F(CompensationServiceTest, HistoryIsCappedByTheRequest) {
  for (uint64_t step = 1; step <= 5; ++step)
    ASSERT_THAT(client_->ReportFootContacts(Step(step)), IsOk());
  absl::StatusOr<v1::Compensation> state = client_->GetCompensation(
      ParseText<v1::CompensationRequest>("source_id: 'test-scanner' max_history: 2"));
  ASSERT_THAT(state, IsOk());
  ASSERT_EQ(state->history_size(), 2);
  EXPECT_EQ(state->history(0).step(), 4u);
  EXPECT_EQ(state->history(1).step(), 5u);
  EXPECT_EQ(state->steps(), 5u);
}

}  // namespace
}  // namespace locus::server
