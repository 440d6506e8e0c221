// A network partition between a locus-server replica and its database: the
// replica reaches PostgreSQL through a TCP proxy of the test's own, which
// then stops forwarding without closing anything, as a dead link or a host
// gone without a word would. Nothing resets the connections, so only the
// replica's own deadlines can tell: its health turns NOT_SERVING within a
// stated bound and a frame is refused UNAVAILABLE instead of hanging; once
// the proxy forwards again the replica serves and stores frames again.

#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "locus/v1/terrain_map_service.grpc.pb.h"
#include "tests/integration/postgres_database_test.h"
#include "tests/integration/server_process.h"
#include "tests/server/server_test_util.h"
#include "tests/server/test_frames.h"
#include "tests/support/status_matchers.h"

namespace locus {
namespace {

using ::locus::server::testing::AwaitHealth;
using ::locus::server::testing::SendProbeFrame;
using ::locus::testing::IsOk;

// What the README promises (storage/README.md, "Errors"): health within
// CheckWritable's 2 s wait after its once-a-second ask, a frame within the
// 15 s a statement may wait. The bounds add room for a loaded machine.
constexpr absl::Duration kNotServingWithin = absl::Seconds(10);
constexpr absl::Duration kRefusedWithin = absl::Seconds(45);

// Accepts TCP connections on 127.0.0.1 and relays each to a Unix socket
// until Freeze(), after which it reads nothing more (the bytes wait in the
// kernel's buffers, every socket open) until Thaw().
class FreezableProxy {
 public:
  explicit FreezableProxy(std::string unix_socket) : target_(std::move(unix_socket)) {
    listener_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t length = sizeof(address);
    if (::bind(listener_, reinterpret_cast<sockaddr*>(&address), sizeof(address)) != 0 ||
        ::listen(listener_, 64) != 0 ||
        ::getsockname(listener_, reinterpret_cast<sockaddr*>(&address), &length) != 0) {
      return;
    }
    port_ = ntohs(address.sin_port);
    thread_ = std::thread([this] { Run(); });
  }
  ~FreezableProxy() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    for (const auto& [a, b] : pairs_) {
      ::close(a);
      ::close(b);
    }
    ::close(listener_);
  }
  int port() const { return port_; }
  void Freeze() { frozen_ = true; }
  void Thaw() { frozen_ = false; }

 private:
  int ConnectTarget() const {
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::strncpy(address.sun_path, target_.c_str(), sizeof(address.sun_path) - 1);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) != 0) {
      ::close(fd);
      return -1;
    }
    return fd;
  }
  // Moves what `from` has to `to`; false when either end is done.
  static bool Relay(int from, int to) {
    char buffer[65536];
    const ssize_t got = ::read(from, buffer, sizeof(buffer));
    if (got <= 0) return false;
    for (ssize_t sent = 0; sent < got;) {
      const ssize_t wrote = ::write(to, buffer + sent, got - sent);
      if (wrote <= 0) return false;
      sent += wrote;
    }
    return true;
  }
  void Run() {
    while (!stop_) {
      std::vector<pollfd> fds{{listener_, POLLIN, 0}};
      const bool frozen = frozen_;
      if (!frozen) {
        for (const auto& [a, b] : pairs_) {
          fds.push_back({a, POLLIN, 0});
          fds.push_back({b, POLLIN, 0});
        }
      }
      if (::poll(fds.data(), fds.size(), 50) <= 0) continue;
      if (fds[0].revents & POLLIN) {
        const int client = ::accept(listener_, nullptr, nullptr);
        const int server = client >= 0 ? ConnectTarget() : -1;
        if (server >= 0) {
          pairs_.emplace_back(client, server);
        } else if (client >= 0) {
          ::close(client);
        }
      }
      if (frozen) continue;
      std::vector<std::pair<int, int>> kept;
      for (std::size_t i = 0; i < (fds.size() - 1) / 2; ++i) {
        const auto [a, b] = pairs_[i];
        const pollfd& from_a = fds[1 + 2 * i];
        const pollfd& from_b = fds[2 + 2 * i];
        bool open = true;
        if (from_a.revents != 0) open = Relay(a, b);
        if (open && from_b.revents != 0) open = Relay(b, a);
        if (open) {
          kept.emplace_back(a, b);
        } else {
          ::close(a);
          ::close(b);
        }
      }
      // Connections accepted in this round come after those polled.
      for (std::size_t i = (fds.size() - 1) / 2; i < pairs_.size(); ++i) kept.push_back(pairs_[i]);
      pairs_ = std::move(kept);
    }
  }

  const std::string target_;
  int listener_ = -1;
  int port_ = 0;
  std::atomic<bool> stop_{false};
  std::atomic<bool> frozen_{false};
  std::vector<std::pair<int, int>> pairs_;  // (client, database), the thread's
  std::thread thread_;
};

class PostgresPartition : public testing::PostgresDatabaseTest {};

TEST_F(PostgresPartition, AReplicaCutOffSaysNotServingAndRefusesFramesUnavailableNotHanging) {
  absl::StatusOr<testing::TestPostgres*> cluster = testing::TestPostgres::Shared();
  ASSERT_THAT(cluster, IsOk());
  FreezableProxy proxy((*cluster)->dir() + "/.s.PGSQL.5432");
  ASSERT_NE(proxy.port(), 0);
  // connect_timeout: a new connection through the frozen proxy gives up too.
  const std::string uri = absl::StrCat("postgresql://locus@127.0.0.1:", proxy.port(), "/",
                                       database_->name(), "?connect_timeout=3");
  auto server = testing::ServerProcess::Start(LOCUS_SERVER_PATH, "postgres:" + uri, dir_, log_);
  ASSERT_THAT(server, IsOk());
  const auto channel = grpc::CreateChannel(server->address(), grpc::InsecureChannelCredentials());
  ASSERT_EQ(SendProbeFrame(channel, 1).status().code(), grpc::StatusCode::OK);
  ASSERT_NE(AwaitHealth(channel, "SERVING", absl::Seconds(10)), std::nullopt);

  proxy.Freeze();
  const std::optional<absl::Duration> said =
      AwaitHealth(channel, "NOT_SERVING", kNotServingWithin + absl::Seconds(20));
  ASSERT_NE(said, std::nullopt) << "still SERVING with the database cut off";
  std::printf("NOT_SERVING %.0f ms after the partition\n", absl::ToDoubleMilliseconds(*said));
  EXPECT_LE(*said, kNotServingWithin);
  const absl::Time sent = absl::Now();
  const v1::FrameAck refused = SendProbeFrame(channel, 2);
  const absl::Duration took = absl::Now() - sent;
  std::printf("a frame refused %s after %.1f s\n",
              std::to_string(static_cast<int>(refused.status().code())).c_str(),
              absl::ToDoubleSeconds(took));
  EXPECT_EQ(refused.status().code(), grpc::StatusCode::UNAVAILABLE) << refused.status().message();
  EXPECT_LE(took, kRefusedWithin);

  proxy.Thaw();
  const std::optional<absl::Duration> back = AwaitHealth(channel, "SERVING", absl::Seconds(60));
  ASSERT_NE(back, std::nullopt) << "never SERVING again";
  std::printf("SERVING %.0f ms after the proxy forwarded again\n",
              absl::ToDoubleMilliseconds(*back));
  EXPECT_EQ(SendProbeFrame(channel, 3).status().code(), grpc::StatusCode::OK);
}

}  // namespace
}  // namespace locus
