#ifndef LOCUS_TESTS_SERVER_IN_PROCESS_SERVER_H_
#define LOCUS_TESTS_SERVER_IN_PROCESS_SERVER_H_

// A test fixture with a real locus-server in-process (memory store, no
// port) and the client library on its in-process channel.

#include <memory>
#include <utility>

#include "client/terrain_map_client.h"
#include "gtest/gtest.h"
#include "server/locus_server.h"
#include "tests/support/status_matchers.h"

namespace locus::server::testing {

class InProcessServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ServerOptions options;
    options.listen_address = "";
    options.store_spec = "memory";
    absl::StatusOr<std::unique_ptr<LocusServer>> server = LocusServer::Start(options);
    ASSERT_THAT(server, ::locus::testing::IsOk());
    server_ = *std::move(server);
    client_ = std::make_unique<client::TerrainMapClient>(server_->InProcessChannel());
  }

  std::unique_ptr<LocusServer> server_;
  std::unique_ptr<client::TerrainMapClient> client_;
};

}  // namespace locus::server::testing

#endif  // LOCUS_TESTS_SERVER_IN_PROCESS_SERVER_H_
