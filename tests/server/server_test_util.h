#ifndef LOCUS_TESTS_SERVER_SERVER_TEST_UTIL_H_
#define LOCUS_TESTS_SERVER_SERVER_TEST_UTIL_H_

// Client-side helpers for the server tests: streaming frames, the health
// check and the reflection service, over any channel; requests from text.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "google/protobuf/text_format.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "locus/v1/terrain_map_service.grpc.pb.h"

namespace locus::server::testing {

// A message from its text format (a test failure when it does not parse).
template <typename T>
T ParseText(const std::string& text) {
  T message;
  EXPECT_TRUE(google::protobuf::TextFormat::ParseFromString(text, &message)) << text;
  return message;
}

// A 1 m square 2-3 m in front of a robot at the origin heading +x, at 10 cm,
// WORLD frame: in view of the test frames with the body near x = 0, out of
// view of one at x = 100.
inline constexpr char kFrontSquareMapRequest[] = R"pb(
  polygon { x_m: 2.0 y_m: -0.5 }
  polygon { x_m: 3.0 y_m: -0.5 }
  polygon { x_m: 3.0 y_m: 0.5 }
  polygon { x_m: 2.0 y_m: 0.5 }
  resolution_m: 0.1
  reference_frame: REFERENCE_FRAME_WORLD
)pb";

struct StreamResult {
  std::vector<v1::FrameAck> acks;
  grpc::Status status;  // of the call
};

// Sends `frames` on one StreamFrames call, half-closes, and collects every
// ack and the final status.
StreamResult StreamAll(v1::TerrainMapService::Stub& stub, const std::vector<v1::Frame>& frames);

// Streams frames 1..count of the plane (test_frames.h), acquired a second
// apart, the body 0.1 m further along +x each frame; a test failure unless
// the call ends OK with every frame acked stored.
void StreamPlaneWalk(v1::TerrainMapService::Stub& stub, int count);

// grpc.health.v1.Health/Check for `service` ("" for the whole server): the
// status's name ("SERVING", ...), or "rpc error: <code>: <message>".
std::string HealthCheck(const std::shared_ptr<grpc::Channel>& channel,
                        const std::string& service = "");

// Polls HealthCheck(channel) until it answers `want`: the time that took,
// or nullopt after `timeout`.
std::optional<absl::Duration> AwaitHealth(const std::shared_ptr<grpc::Channel>& channel,
                                          const std::string& want, absl::Duration timeout);

// One plane frame of source "probe" with `frame_id`, streamed alone: its
// ack (a default FrameAck when none came).
v1::FrameAck SendProbeFrame(const std::shared_ptr<grpc::Channel>& channel, uint64_t frame_id);

// The service names the reflection service lists.
absl::StatusOr<std::vector<std::string>> ReflectionListServices(
    const std::shared_ptr<grpc::Channel>& channel);

// What reflection answers for file_containing_symbol: serialized
// google.protobuf.FileDescriptorProto, the file defining `symbol` and the
// files it imports. NOT_FOUND naming the symbol when reflection has none.
absl::StatusOr<std::vector<std::string>> ReflectionFilesContaining(
    const std::shared_ptr<grpc::Channel>& channel, const std::string& symbol);

}  // namespace locus::server::testing

#endif  // LOCUS_TESTS_SERVER_SERVER_TEST_UTIL_H_
