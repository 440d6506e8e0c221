#ifndef LOCUS_TESTS_SERVER_SERVER_TEST_UTIL_H_
#define LOCUS_TESTS_SERVER_SERVER_TEST_UTIL_H_

// Client-side helpers for the server tests: streaming frames, the health
// check and the reflection service, over any channel.

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "grpcpp/grpcpp.h"
#include "locus/v1/terrain_map_service.grpc.pb.h"

namespace locus::server::testing {

struct StreamResult {
  std::vector<v1::FrameAck> acks;
  grpc::Status status;  // of the call
};

// Sends `frames` on one StreamFrames call, half-closes, and collects every
// ack and the final status.
StreamResult StreamAll(v1::TerrainMapService::Stub& stub, const std::vector<v1::Frame>& frames);

// grpc.health.v1.Health/Check for `service` ("" for the whole server): the
// status's name ("SERVING", ...), or "rpc error: <code>: <message>".
std::string HealthCheck(const std::shared_ptr<grpc::Channel>& channel,
                        const std::string& service = "");

// The service names the reflection service lists.
absl::StatusOr<std::vector<std::string>> ReflectionListServices(
    const std::shared_ptr<grpc::Channel>& channel);

}  // namespace locus::server::testing

#endif  // LOCUS_TESTS_SERVER_SERVER_TEST_UTIL_H_
