#ifndef LOCUS_TESTS_INTEGRATION_BRIDGE_SOURCES_FIXTURE_H_
#define LOCUS_TESTS_INTEGRATION_BRIDGE_SOURCES_FIXTURE_H_

// The bridge's sources through the real programs: locus-server processes
// (each on its own store), locus-bridge runs, and maps through the real
// client library. Keeps the logs and stores of a failed test for a look.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "client/terrain_map_client.h"
#include "gtest/gtest.h"
#include "tests/integration/child_process.h"
#include "tests/integration/server_process.h"
#include "tests/support/status_matchers.h"

namespace locus::testing {

class BridgeSourcesTest : public ::testing::Test {
 public:
  void SetUp() override {
    dir_ = MakeTempDir();
    log_ = dir_ + "/programs.log";
  }
  void TearDown() override {
    for (auto& [name, server] : servers_) {
      absl::StatusOr<int> code = server.Stop();
      EXPECT_THAT(code, IsOk());
    }
    servers_.clear();
    KeepForALookIfFailed(dir_, log_, HasFailure());
  }

  // Starts a locus-server with a RocksDB store of its own, dir_/<name>:
  // its address, "" on failure.
  std::string StartServer(const std::string& name) {
    absl::StatusOr<ServerProcess> server =
        ServerProcess::Start(LOCUS_SERVER_PATH, "rocksdb:" + dir_ + "/" + name, dir_, log_);
    EXPECT_THAT(server, IsOk());
    if (!server.ok()) return "";
    const std::string address = server->address();
    servers_.emplace(name, std::move(*server));
    return address;
  }

  // SIGTERM to server `name`, expecting a clean exit (its store can then be
  // opened in-process).
  void StopServer(const std::string& name) {
    auto it = servers_.find(name);
    ASSERT_NE(it, servers_.end());
    absl::StatusOr<int> code = it->second.Stop();
    EXPECT_THAT(code, IsOk());
    if (code.ok()) {
      EXPECT_EQ(*code, 0);
    }
    servers_.erase(it);
  }

  // Runs locus-bridge --server `address` `args` to its end: the exit code.
  int RunBridge(const std::string& address, std::vector<std::string> args) {
    args.insert(args.begin(), {"--server", address});
    absl::StatusOr<int> code = RunProgram(LOCUS_BRIDGE_PATH, args, log_, absl::Seconds(120));
    EXPECT_THAT(code, IsOk());
    return code.ok() ? *code : -1;
  }

  // The map `request` of the server at `address`.
  static absl::StatusOr<core::ElevationMap> MapOf(const std::string& address,
                                                  const v1::MapRequest& request);
  // The server's frames_stored; -1 (and a test failure) when it cannot say.
  static int64_t FramesStored(const std::string& address);

  std::string dir_;
  std::string log_;
  std::map<std::string, ServerProcess> servers_;
};

}  // namespace locus::testing

#endif  // LOCUS_TESTS_INTEGRATION_BRIDGE_SOURCES_FIXTURE_H_
