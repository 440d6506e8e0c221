#include "tests/integration/bridge_sources_fixture.h"

#include <memory>

#include "tests/integration/walk_maps.h"

namespace locus::testing {

absl::StatusOr<core::ElevationMap> BridgeSourcesTest::MapOf(const std::string& address,
                                                            const v1::MapRequest& request) {
  absl::StatusOr<client::ElevationMapReply> reply = RequestMap(address, request);
  if (!reply.ok()) return reply.status();
  return reply->map;
}

int64_t BridgeSourcesTest::FramesStored(const std::string& address) {
  absl::StatusOr<std::unique_ptr<client::TerrainMapClient>> client =
      client::TerrainMapClient::Connect(address);
  EXPECT_THAT(client, IsOk());
  if (!client.ok()) return -1;
  EXPECT_THAT((*client)->WaitForReady(absl::Seconds(10)), IsOk());
  absl::StatusOr<v1::Stats> stats = (*client)->GetStats();
  EXPECT_THAT(stats, IsOk());
  return stats.ok() ? static_cast<int64_t>(stats->frames_stored()) : -1;
}

}  // namespace locus::testing
