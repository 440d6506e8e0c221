// Frames of one stream under the same (source_id, frame_id) are stored in
// the order they were sent, whatever the number of ingest workers: the
// first is stored, a resent copy is acked duplicate, and another frame under
// the key is refused ALREADY_EXISTS, every time. (Two workers used to take
// two such frames in either order.)

#include <memory>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "locus/v1/terrain_map_service.grpc.pb.h"
#include "server/locus_server.h"
#include "tests/server/server_test_util.h"
#include "tests/server/test_frames.h"
#include "tests/storage/stored_frames.h"
#include "tests/support/status_matchers.h"

namespace locus::server {
namespace {

using ::locus::testing::IsOk;
using testing::MakePlaneFrame;
using testing::MakePlaneFrameProto;
using testing::PlaneFrameOptions;
using ::testing::SizeIs;

constexpr int kKeys = 64;

PlaneFrameOptions FrameOf(uint64_t frame_id, double ground_z_m) {
  return {.frame_id = frame_id,
          .acquired_ns = 1'000'000'000LL * static_cast<int64_t>(frame_id),
          .ground_z_m = ground_z_m};
}

TEST(SameKeyStreamOrderTest, FirstSentIsStoredThenDuplicateThenConflictWithTwoIngestWorkers) {
  ServerOptions options;
  options.listen_address = "";
  options.store_spec = "memory";
  ASSERT_EQ(options.ingest_workers, 2) << "the program's default, which this test is about";
  absl::StatusOr<std::unique_ptr<LocusServer>> server = LocusServer::Start(options);
  ASSERT_THAT(server, IsOk());
  std::unique_ptr<v1::TerrainMapService::Stub> stub =
      v1::TerrainMapService::NewStub((*server)->InProcessChannel());

  // Each key three times in a row: a frame, the same again, another one.
  std::vector<v1::Frame> frames;
  for (uint64_t id = 1; id <= kKeys; ++id) {
    frames.push_back(MakePlaneFrameProto(FrameOf(id, 0.0)));
    frames.push_back(MakePlaneFrameProto(FrameOf(id, 0.0)));
    frames.push_back(MakePlaneFrameProto(FrameOf(id, 0.3)));
  }
  const testing::StreamResult result = testing::StreamAll(*stub, frames);
  ASSERT_TRUE(result.status.ok()) << result.status.error_message();
  ASSERT_THAT(result.acks, SizeIs(frames.size()));

  int out_of_order = 0;
  for (uint64_t id = 1; id <= kKeys; ++id) {
    const std::size_t first = 3 * (id - 1);
    const v1::FrameAck& stored = result.acks[first];
    const v1::FrameAck& resent = result.acks[first + 1];
    const v1::FrameAck& other = result.acks[first + 2];
    const bool in_order = stored.status().code() == grpc::StatusCode::OK && !stored.duplicate() &&
                          resent.status().code() == grpc::StatusCode::OK && resent.duplicate() &&
                          other.status().code() == grpc::StatusCode::ALREADY_EXISTS;
    if (!in_order) ++out_of_order;
    EXPECT_TRUE(in_order) << "frame " << id << ": acks " << stored.ShortDebugString() << " | "
                          << resent.ShortDebugString() << " | " << other.ShortDebugString();
    // The stored frame is the first sent (ground at z 0), not the other.
    absl::StatusOr<std::shared_ptr<const core::PreprocessedFrame>> kept =
        (*server)->image_queue().Load({"test-scanner", id});
    ASSERT_THAT(kept, IsOk());
    EXPECT_TRUE(locus::testing::SameBits(
        (*kept)->range_m, core::PreprocessFrame(MakePlaneFrame(FrameOf(id, 0.0)))->range_m))
        << "frame " << id;
  }
  EXPECT_EQ(out_of_order, 0) << "of " << kKeys << " keys";
  EXPECT_EQ((*server)->image_queue().size(), static_cast<std::size_t>(kKeys));
}

}  // namespace
}  // namespace locus::server
