// A client given several replicas spreads its calls over them (gRPC's
// round_robin), and refuses a list it cannot use.

#include <cstdio>
#include <memory>

#include "client/terrain_map_client.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/client/fake_terrain_map_service.h"
#include "tests/support/status_matchers.h"

namespace locus::client {
namespace {

using ::locus::testing::FakeServer;
using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;
using ::testing::HasSubstr;

TEST(RoundRobinTest, AStaticListOfReplicasSharesTheCallsBetweenThem) {
  FakeServer a, b;
  auto client = TerrainMapClient::Connect(a.address() + "," + b.address());
  ASSERT_THAT(client, IsOk());
  ASSERT_THAT((*client)->WaitForReady(absl::Seconds(10)), IsOk());
  constexpr int kCalls = 20;
  for (int i = 0; i < kCalls; ++i) {
    // The fakes answer an empty map, which the client refuses to decode:
    // what counts here is which replica was asked.
    (void)(*client)->GetElevationMap(v1::MapRequest(), absl::Seconds(5));
  }
  std::printf("round robin over 2 replicas: %d and %d of %d calls\n", a.service().map_calls(),
              b.service().map_calls(), kCalls);
  EXPECT_EQ(a.service().map_calls() + b.service().map_calls(), kCalls);
  // Both replicas are connected once WaitForReady answered from one; round
  // robin then alternates, so each takes a fair share.
  EXPECT_GE(a.service().map_calls(), kCalls / 4);
  EXPECT_GE(b.service().map_calls(), kCalls / 4);
}

TEST(RoundRobinTest, AListEntryThatIsNotAnIpv4AddressIsRefusedNamingDns) {
  for (const char* address :
       {"127.0.0.1:1,replica-b:50051", "127.0.0.1:1,127.0.0.1", "127.0.0.1:1,127.0.0.1:99999"}) {
    EXPECT_THAT(TerrainMapClient::Connect(address),
                StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("dns:///")))
        << address;
  }
}

TEST(RoundRobinTest, ADnsNameIsTakenAsGrpcResolvesIt) {
  FakeServer a;
  auto client = TerrainMapClient::Connect("dns:///" + a.address());
  ASSERT_THAT(client, IsOk());
  EXPECT_THAT((*client)->WaitForReady(absl::Seconds(10)), IsOk());
}

}  // namespace
}  // namespace locus::client
