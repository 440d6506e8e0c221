// A simulated walk (locus_sim) through the real server: the server's map is
// exactly the Locus solver's over the same frames, so the transport, the
// store and the Image Queue Manager add nothing and lose nothing.

#include <chrono>
#include <cstring>
#include <memory>
#include <vector>

#include "core/locus_solver.h"
#include "core/preprocessed_frame.h"
#include "google/protobuf/text_format.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "locus/v1/terrain_map_service.grpc.pb.h"
#include "proto/conversions.h"
#include "sensor_bridge/sim/walk.h"
#include "server/locus_server.h"
#include "tests/server/server_test_util.h"
#include "tests/support/status_matchers.h"

namespace locus::server {
namespace {

using ::locus::testing::IsOk;

constexpr char kPatchAhead[] = R"pb(
  polygon { x_m: 2.0 y_m: -1.0 }
  polygon { x_m: 4.0 y_m: -1.0 }
  polygon { x_m: 4.0 y_m: 1.0 }
  polygon { x_m: 2.0 y_m: 1.0 }
  resolution_m: 0.05
  reference_frame: REFERENCE_FRAME_BODY_CURRENT
)pb";

TEST(SimulatedWalkTest, ServerMapEqualsTheSolversMapOverTheSameFrames) {
  sim::SimulatedWalk walk =
      sim::MakeScenarioWalk(sim::Scenario::kObstacleCourse, /*noise_sigma_m=*/0.02, /*seed=*/7);
  std::vector<core::RangeFrame> frames;
  std::vector<v1::Frame> wire;
  for (int i = 0; i < 4; ++i) {
    frames.push_back(walk.NextFrame());
    proto::FrameToProto(frames.back(), &wire.emplace_back());
  }

  ServerOptions options;
  options.listen_address = "";
  options.store_spec = "memory";
  absl::StatusOr<std::unique_ptr<LocusServer>> server = LocusServer::Start(options);
  ASSERT_THAT(server, IsOk());
  auto stub = v1::TerrainMapService::NewStub((*server)->InProcessChannel());
  testing::StreamResult streamed = testing::StreamAll(*stub, wire);
  ASSERT_TRUE(streamed.status.ok()) << streamed.status.error_message();
  ASSERT_EQ(streamed.acks.size(), frames.size());
  for (const v1::FrameAck& ack : streamed.acks) {
    ASSERT_EQ(ack.status().code(), 0) << ack.status().message();
  }

  // A patch ahead of the last body pose, in the body frame.
  v1::MapRequest request;
  ASSERT_TRUE(google::protobuf::TextFormat::ParseFromString(kPatchAhead, &request));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
  v1::ElevationMap served;
  grpc::Status status = stub->GetElevationMap(&context, request, &served);
  ASSERT_TRUE(status.ok()) << status.error_message();
  // The map stops once it is settled (newest first, batches of 1, 2, ...
  // frames): it examined the newest `examined` frames and skipped the rest.
  const uint32_t examined = served.stats().images_examined();
  ASSERT_GE(examined, 1u);
  ASSERT_LE(examined, frames.size());
  EXPECT_EQ(served.stats().images_skipped(), frames.size() - examined);
  EXPECT_GT(served.stats().cells_known(), 0u);

  // The same computation without the server.
  absl::StatusOr<proto::ParsedMapRequest> parsed = proto::MapRequestFromProto(request);
  ASSERT_THAT(parsed, IsOk());
  parsed->spec.map_in_world = frames.back().robot.body_in_world;
  std::vector<core::PreprocessedFrame> preprocessed;
  for (auto it = frames.rbegin(); it != frames.rend(); ++it) {
    absl::StatusOr<core::PreprocessedFrame> p = core::PreprocessFrame(*it, options.preprocess);
    ASSERT_THAT(p, IsOk());
    preprocessed.push_back(*std::move(p));
  }
  std::vector<const core::PreprocessedFrame*> newest_first;
  for (const core::PreprocessedFrame& p : preprocessed) newest_first.push_back(&p);
  // Settled: the older frames would not have changed a cell.
  absl::StatusOr<core::ElevationMap> every_frame =
      core::LocusSolver(options.solver).Solve(parsed->spec, newest_first);
  ASSERT_THAT(every_frame, IsOk());
  newest_first.resize(examined);
  absl::StatusOr<core::ElevationMap> direct =
      core::LocusSolver(options.solver).Solve(parsed->spec, newest_first);
  ASSERT_THAT(direct, IsOk());
  EXPECT_EQ(direct->label, every_frame->label);
  EXPECT_EQ(direct->elevation_m.size(), every_frame->elevation_m.size());
  EXPECT_EQ(0, std::memcmp(direct->elevation_m.data(), every_frame->elevation_m.data(),
                           direct->elevation_m.size() * sizeof(float)));
  v1::ElevationMap expected;
  proto::ElevationMapToProto(*direct, v1::REFERENCE_FRAME_BODY_CURRENT, &expected);
  expected.mutable_stats()->set_images_skipped(served.stats().images_skipped());

  // The server also says which correction was in force (open loop: 0 for
  // the one source); the solver alone knows nothing of sources.
  ASSERT_EQ(served.stats().corrections_size(), 1);
  EXPECT_EQ(served.stats().corrections(0).source_id(), frames.back().source_id);
  EXPECT_EQ(served.stats().corrections(0).delta_z_m(), 0.0);
  served.mutable_stats()->clear_corrections();
  served.mutable_stats()->clear_compute_ms();
  expected.mutable_stats()->clear_compute_ms();
  EXPECT_EQ(served.SerializeAsString(), expected.SerializeAsString());
}

}  // namespace
}  // namespace locus::server
