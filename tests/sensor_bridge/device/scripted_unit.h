#ifndef LOCUS_TESTS_SENSOR_BRIDGE_DEVICE_SCRIPTED_UNIT_H_
#define LOCUS_TESTS_SENSOR_BRIDGE_DEVICE_SCRIPTED_UNIT_H_

// A scanner's acquisition unit reduced to a script, on a real loopback
// socket: the driver tests' other end.

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "gtest/gtest.h"

namespace locus::device::testing {

// Serves one scripted byte string per connection on 127.0.0.1:0 (after
// `delay`), then closes it, or for a stall holds it open (until the unit is
// destroyed) while it takes the next connection.
class ScriptedUnit {
 public:
  struct Connection {
    std::string bytes;
    bool stall = false;
    absl::Duration delay = absl::ZeroDuration();  // silence before the bytes
  };
  explicit ScriptedUnit(std::vector<Connection> script) : script_(std::move(script)) {
    listener_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t length = sizeof(addr);
    EXPECT_EQ(::bind(listener_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)), 0);
    EXPECT_EQ(::listen(listener_, 4), 0);
    ::getsockname(listener_, reinterpret_cast<sockaddr*>(&addr), &length);
    port_ = ntohs(addr.sin_port);
    thread_ = std::thread([this] { Serve(); });
  }
  ~ScriptedUnit() {
    ::shutdown(listener_, SHUT_RDWR);
    thread_.join();
    for (const int fd : held_) ::close(fd);
    ::close(listener_);
  }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }

 private:
  void Serve() {
    for (const Connection& connection : script_) {
      const int client = ::accept(listener_, nullptr, nullptr);
      if (client < 0) return;
      absl::SleepFor(connection.delay);
      std::size_t sent = 0;
      while (sent < connection.bytes.size()) {
        const ssize_t n = ::send(client, connection.bytes.data() + sent,
                                 connection.bytes.size() - sent, MSG_NOSIGNAL);
        if (n <= 0) break;
        sent += static_cast<std::size_t>(n);
      }
      if (connection.stall) {
        held_.push_back(client);
      } else {
        ::close(client);
      }
    }
  }

  std::vector<Connection> script_;
  int listener_ = -1;
  int port_ = 0;
  std::vector<int> held_;  // the serving thread's until it is joined
  std::thread thread_;
};

}  // namespace locus::device::testing

#endif  // LOCUS_TESTS_SENSOR_BRIDGE_DEVICE_SCRIPTED_UNIT_H_
