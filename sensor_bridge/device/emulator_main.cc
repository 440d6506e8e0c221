// locus-scanner-emulator: a scanner's acquisition unit, emulated. Serves
// the simulator's walk as raw frames (raw_scan_format.h) to one TCP client
// at a time, at the scanner's rate, so the bridge's device driver is tested
// against another process over a real socket.
//
//   locus-scanner-emulator --listen 127.0.0.1:0 --port_file F
//       --scenario obstacle-course|field|dem:FILE [--dem_scale H[,V]]
//       [--dem_reflectance A|FILE] [--seed K] [--noise_m S]
//       [--frames N] [--rate_hz 2] [--cut_after_bytes B]
//
// Each connection gets the walk's next frames; a frame the client does not
// take whole (it disconnects, or --cut_after_bytes cuts it) is lost, as on
// a real scanner that acquires on. Exits 0 once --frames frames are
// acquired, 2 for bad flags, 1 when it cannot listen.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "program/command_line.h"
#include "program/logging.h"
#include "sensor_bridge/device/raw_scan.h"
#include "sensor_bridge/device/raw_scan_format.h"
#include "sensor_bridge/sim/dem_scenario.h"
#include "sensor_bridge/sim/terrains.h"
#include "sensor_bridge/sim/walk.h"

ABSL_FLAG(std::string, listen, "127.0.0.1:0", "Listen on IPv4 HOST:PORT (port 0: any free one)");
ABSL_FLAG(std::string, port_file, "", "When set, the port is written here once listening");
ABSL_FLAG(std::string, scenario, "obstacle-course",
          "Simulated terrain: obstacle-course | field | dem:FILE (GeoTIFF or .npy)");
ABSL_FLAG(std::string, dem_scale, "1", "dem: H[,V], as locus-bridge's --dem-scale");
ABSL_FLAG(std::string, dem_reflectance, "1", "dem: albedo or raster, as locus-bridge's");
ABSL_FLAG(uint64_t, seed, 1, "Seed of the simulated terrain and noise");
ABSL_FLAG(double, noise_m, 0.0, "Simulated range noise, one sigma, metres, >= 0");
ABSL_FLAG(int64_t, frames, 0, "Acquire this many frames, then exit; 0: serve forever");
ABSL_FLAG(double, rate_hz, 2.0,
          "Frames a second (the scanner's 2); 0: as fast as the client reads");
ABSL_FLAG(int64_t, cut_after_bytes, 0,
          "Test fault: close the first connection after this many bytes (0: never)");

namespace locus::device {
namespace {

using program::kExitFailure;
using program::kExitUsage;

// Exit `code`, logged as the error event "usage_error" (bad flags) or
// "failed".
int Fail(int code, const std::string& message) {
  program::Log(program::LogLevel::kError, code == kExitUsage ? "usage_error" : "failed",
               {{"message", message}});
  return code;
}

// Listens on IPv4 `address`: the socket, or -1 with `error` set.
int Listen(const std::string& address, int& port, std::string& error) {
  const std::size_t colon = address.rfind(':');
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  if (colon == std::string::npos || !absl::SimpleAtoi(address.substr(colon + 1), &port) ||
      port < 0 || port > 65535 ||
      ::inet_pton(AF_INET, address.substr(0, colon).c_str(), &addr.sin_addr) != 1) {
    error = absl::StrCat("--listen: \"", address, "\" is not IPV4:PORT");
    return -1;
  }
  addr.sin_port = htons(static_cast<uint16_t>(port));
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
  socklen_t length = sizeof(addr);
  if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0 ||
      ::listen(fd, 1) != 0 || ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &length) != 0) {
    error = absl::StrCat("cannot listen on ", address, ": ", std::strerror(errno));
    if (fd >= 0) ::close(fd);
    return -1;
  }
  port = ntohs(addr.sin_port);
  return fd;
}

// Written whole, then renamed: a reader never sees half a number.
bool WritePortFile(const std::string& path, int port) {
  const std::string temp = path + ".tmp";
  {
    std::ofstream out(temp);
    out << port << "\n";
    if (!out) return false;
  }
  std::error_code error;
  std::filesystem::rename(temp, path, error);
  return !error;
}

// Sends bytes [0, limit) of `bytes`: false when the client is gone.
bool SendAll(int fd, const std::string& bytes, std::size_t limit) {
  std::size_t sent = 0;
  while (sent < limit) {
    const ssize_t n = ::send(fd, bytes.data() + sent, limit - sent, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    sent += static_cast<std::size_t>(n);
  }
  return true;
}

// The walk --scenario names (and the dem flags, for dem:FILE).
absl::StatusOr<sim::SimulatedWalk> MakeWalk(double noise_m) {
  const std::string name = absl::GetFlag(FLAGS_scenario);
  const uint64_t seed = absl::GetFlag(FLAGS_seed);
  if (absl::StartsWith(name, "dem:")) {
    absl::StatusOr<sim::DemScenarioOptions> options = sim::DemScenarioOptionsFromFlags(
        name.substr(4), absl::GetFlag(FLAGS_dem_scale), absl::GetFlag(FLAGS_dem_reflectance));
    if (!options.ok()) return options.status();
    absl::StatusOr<sim::DemScenario> dem = sim::LoadDemScenario(*options);
    if (!dem.ok()) return dem.status();
    return sim::MakeDemWalk(*dem, noise_m, seed, "emulator");
  }
  absl::StatusOr<sim::Scenario> scenario = sim::ParseScenario(name);
  if (!scenario.ok()) return scenario.status();
  return sim::MakeScenarioWalk(*scenario, noise_m, seed, "emulator");
}

int Run() {
  const double noise_m = absl::GetFlag(FLAGS_noise_m);
  const double rate_hz = absl::GetFlag(FLAGS_rate_hz);
  const int64_t frames = absl::GetFlag(FLAGS_frames);
  if (!(noise_m >= 0.0) || !(rate_hz >= 0.0) || frames < 0) {
    return Fail(kExitUsage, "--noise_m, --rate_hz and --frames must be >= 0");
  }
  int port = 0;
  std::string error;
  const int listener = Listen(absl::GetFlag(FLAGS_listen), port, error);
  if (listener < 0) return Fail(error.rfind("--listen", 0) == 0 ? kExitUsage : kExitFailure, error);
  const std::string port_file = absl::GetFlag(FLAGS_port_file);
  if (!port_file.empty() && !WritePortFile(port_file, port)) {
    return Fail(kExitFailure, absl::StrCat("cannot write --port_file ", port_file));
  }
  std::printf("locus-scanner-emulator listening on port %d\n", port);
  std::fflush(stdout);

  absl::StatusOr<sim::SimulatedWalk> walk = MakeWalk(noise_m);
  if (!walk.ok()) {
    return Fail(absl::IsInvalidArgument(walk.status()) ? kExitUsage : kExitFailure,
                std::string(walk.status().message()));
  }
  int64_t cut_after = absl::GetFlag(FLAGS_cut_after_bytes);
  int64_t acquired = 0;
  absl::Time next_due = absl::Now();
  while (frames == 0 || acquired < frames) {
    const int client = ::accept(listener, nullptr, nullptr);
    if (client < 0) {
      if (errno == EINTR) continue;
      return Fail(kExitFailure, absl::StrCat("accept: ", std::strerror(errno)));
    }
    std::printf("client connected\n");
    std::fflush(stdout);
    int64_t sent_on_connection = 0;
    while (frames == 0 || acquired < frames) {
      if (rate_hz > 0.0) {
        absl::SleepFor(next_due - absl::Now());
        next_due = std::max(next_due, absl::Now() - absl::Seconds(1.0 / rate_hz)) +
                   absl::Seconds(1.0 / rate_hz);
      }
      const core::RangeFrame frame = walk->NextFrame();
      ++acquired;
      const std::string bytes = EncodeRawScan(ScanFromFrame(frame));
      std::size_t limit = bytes.size();
      const bool cut =
          cut_after > 0 && sent_on_connection + static_cast<int64_t>(limit) > cut_after;
      if (cut) limit = static_cast<std::size_t>(cut_after - sent_on_connection);
      const bool delivered = SendAll(client, bytes, limit);
      sent_on_connection += static_cast<int64_t>(limit);
      if (cut) {
        std::printf("cut the connection after %lld bytes, %zu of frame %llu's %zu\n",
                    static_cast<long long>(cut_after), limit,
                    static_cast<unsigned long long>(frame.frame_id), bytes.size());
        cut_after = 0;
        break;
      }
      if (!delivered) {
        std::printf("client gone; frame %llu lost\n",
                    static_cast<unsigned long long>(frame.frame_id));
        break;
      }
      std::printf("served frame %llu\n", static_cast<unsigned long long>(frame.frame_id));
      std::fflush(stdout);
    }
    std::fflush(stdout);
    ::close(client);
  }
  ::close(listener);
  return 0;
}

}  // namespace
}  // namespace locus::device

int main(int argc, char** argv) {
  const locus::program::ProgramInfo info{
      .name = "locus-scanner-emulator",
      .usage =
          "locus-scanner-emulator --listen HOST:PORT [--port_file F] --scenario "
          "obstacle-course|field|dem:FILE [--dem_scale H[,V]] [--dem_reflectance A|FILE] "
          "[--seed K] [--noise_m S] [--frames N] [--rate_hz 2] [--cut_after_bytes B]",
      .flag_sources = {"sensor_bridge/device/emulator_main.cc"}};
  const std::vector<std::string> positional =
      locus::program::ParseProgramCommandLine(argc, argv, info);
  if (!positional.empty()) {
    return locus::program::PrintUsageError(info, "unexpected positional argument");
  }
  return locus::device::Run();
}
