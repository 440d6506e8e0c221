#ifndef LOCUS_TESTS_INTEGRATION_POSTGRES_REPLICA_SET_H_
#define LOCUS_TESTS_INTEGRATION_POSTGRES_REPLICA_SET_H_

// What the replica failure tests share: real locus-server replicas over one
// database of a real PostgreSQL cluster, the real bridge's acks read from its
// output, and the frames the database holds read back through the store
// itself (every record's checksum checked).

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "client/terrain_map_client.h"
#include "storage/postgres_frame_store.h"
#include "tests/integration/server_process.h"

namespace locus::testing {

// A frame the bridge said was acked: "frame SOURCE/ID acked duplicate=...".
struct AckedFrame {
  std::string source_id;
  uint64_t frame_id = 0;
  bool duplicate = false;
};

// Every acked frame in a bridge's output, by (source, id).
inline std::map<std::pair<std::string, uint64_t>, AckedFrame> AckedFrames(
    const std::string& output) {
  std::map<std::pair<std::string, uint64_t>, AckedFrame> acked;
  static const std::regex kAcked(R"(frame ([^ ]*)/(\d+) acked duplicate=(true|false))");
  std::istringstream lines(output);
  for (std::string line; std::getline(lines, line);) {
    std::smatch match;
    if (std::regex_search(line, match, kAcked)) {
      AckedFrame frame{match[1], std::stoull(match[2]), match[3] == "true"};
      acked[{frame.source_id, frame.frame_id}] = frame;
    }
  }
  return acked;
}

// Of `acked`, the frames the database at `uri` does not hold readable
// (stored, its record intact), each with why; empty when it holds them all.
inline std::vector<std::string> AckedFramesNotReadable(
    const std::string& uri, const std::map<std::pair<std::string, uint64_t>, AckedFrame>& acked) {
  absl::StatusOr<std::unique_ptr<storage::FrameStore>> store = storage::OpenPostgresFrameStore(uri);
  if (!store.ok()) return {absl::StrCat("the database: ", store.status().ToString())};
  std::vector<std::string> missing;
  for (const auto& [key, frame] : acked) {
    absl::StatusOr<core::PreprocessedFrame> read = (*store)->Get({key.first, key.second});
    if (!read.ok()) missing.push_back(read.status().ToString());
  }
  return missing;
}

// Replicas of `server_program` (a locus-server) over the database at `uri`,
// on free ports, and a client to each kept for the whole test.
class ReplicaSet {
 public:
  ReplicaSet(std::string server_program, std::string uri, std::string dir, std::string log)
      : program_(std::move(server_program)),
        uri_(std::move(uri)),
        dir_(std::move(dir)),
        log_(std::move(log)) {}

  // Starts one more replica; its address ("" when it did not start).
  std::string Start(const std::vector<std::string>& extra_args = {}) {
    absl::StatusOr<ServerProcess> server =
        ServerProcess::Start(program_, "postgres:" + uri_, dir_, log_, extra_args);
    if (!server.ok()) return "";
    replicas_.push_back(std::make_unique<ServerProcess>(std::move(*server)));
    return replicas_.back()->address();
  }
  // Starts replica `i` again (after a kill) on the port it had, so that a
  // client's list of addresses still names it.
  bool Restart(int i) {
    const int port = replicas_[i]->port();
    clients_.erase(i);
    replicas_[i].reset();
    absl::StatusOr<ServerProcess> server =
        ServerProcess::Start(program_, "postgres:" + uri_, dir_, log_, {}, port);
    if (!server.ok()) return false;
    replicas_[i] = std::make_unique<ServerProcess>(std::move(*server));
    return true;
  }
  ServerProcess& replica(int i) { return *replicas_[i]; }
  std::string address(int i) const { return replicas_[i]->address(); }
  // "A,B": round robin over every replica (client/README.md).
  std::string AllAddresses() const {
    std::string list;
    for (const auto& replica : replicas_) {
      absl::StrAppend(&list, list.empty() ? "" : ",", replica->address());
    }
    return list;
  }

  // The replica's counters, or its error (it is down).
  absl::StatusOr<v1::Stats> Stats(int i) {
    std::unique_ptr<client::TerrainMapClient>& client = clients_[i];
    if (client == nullptr) {
      client::ClientOptions options;
      options.keepalive_time = absl::InfiniteDuration();  // postgres_replicas_test.cc: why
      auto connected = client::TerrainMapClient::Connect(address(i), options);
      if (!connected.ok()) return connected.status();
      client = *std::move(connected);
    }
    return client->GetStats();
  }

  // Waits up to `timeout` for replica `i` to hold `frames` frames or more;
  // what it held last (-1: it never answered).
  int64_t AwaitFramesHeld(int i, int64_t frames, absl::Duration timeout) {
    const absl::Time deadline = absl::Now() + timeout;
    int64_t held = -1;
    do {
      absl::StatusOr<v1::Stats> stats = Stats(i);
      if (stats.ok()) held = static_cast<int64_t>(stats->frames_held());
      if (held >= frames) return held;
      absl::SleepFor(absl::Milliseconds(50));
    } while (absl::Now() < deadline);
    return held;
  }

  // Clients go before their servers.
  ~ReplicaSet() {
    clients_.clear();
    replicas_.clear();
  }

 private:
  const std::string program_;
  const std::string uri_;
  const std::string dir_;
  const std::string log_;
  std::vector<std::unique_ptr<ServerProcess>> replicas_;
  std::map<int, std::unique_ptr<client::TerrainMapClient>> clients_;
};

}  // namespace locus::testing

#endif  // LOCUS_TESTS_INTEGRATION_POSTGRES_REPLICA_SET_H_
