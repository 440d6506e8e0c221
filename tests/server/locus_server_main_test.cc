// locus-server as a process: flags, the port file, the banner, health over
// TCP, and a clean exit on SIGTERM.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "gmock/gmock.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "locus/v1/terrain_map_service.grpc.pb.h"
#include "tests/server/server_test_util.h"

#ifndef LOCUS_SERVER_BINARY
#error "LOCUS_SERVER_BINARY must name the locus-server executable"
#endif

namespace locus::server {
namespace {

using ::testing::HasSubstr;

namespace fs = std::filesystem;

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream contents;
  contents << in.rdbuf();
  return contents.str();
}

class ServerProcess {
 public:
  explicit ServerProcess(std::vector<std::string> args) {
    dir_ = fs::path(::testing::TempDir()) /
           ("locus_server_main_" + std::to_string(getpid()) + "_" + std::to_string(counter_++));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::vector<char*> argv;
    args.insert(args.begin(), LOCUS_SERVER_BINARY);
    for (std::string& arg : args) argv.push_back(arg.data());
    argv.push_back(nullptr);
    pid_ = fork();
    if (pid_ == 0) {
      std::freopen((dir_ / "stdout").c_str(), "w", stdout);
      std::freopen((dir_ / "stderr").c_str(), "w", stderr);
      execv(argv[0], argv.data());
      _exit(127);
    }
  }

  ~ServerProcess() {
    if (pid_ > 0 && !exited_) {
      kill(pid_, SIGKILL);
      Wait();
    }
    fs::remove_all(dir_);
  }

  const fs::path& dir() const { return dir_; }

  // The exit code, or 128 + signal.
  int Wait() {
    int status = 0;
    waitpid(pid_, &status, 0);
    exited_ = true;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }

  // The exit code (or 128 + signal) once the child exits within `timeout`;
  // nullopt while it still runs.
  std::optional<int> WaitFor(std::chrono::milliseconds timeout) {
    const auto give_up = std::chrono::steady_clock::now() + timeout;
    do {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        exited_ = true;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    } while (std::chrono::steady_clock::now() < give_up);
    return std::nullopt;
  }

  void Signal(int signal_number) { kill(pid_, signal_number); }

  std::string Stdout() const { return ReadFile(dir_ / "stdout"); }
  std::string Stderr() const { return ReadFile(dir_ / "stderr"); }

 private:
  static inline int counter_ = 0;
  fs::path dir_;
  pid_t pid_ = -1;
  bool exited_ = false;
};

TEST(LocusServerMainTest, ListensOnAPickedPortAnswersHealthAndStopsOnSigterm) {
  const fs::path tmp = fs::path(::testing::TempDir()) / ("port_" + std::to_string(getpid()));
  const fs::path port_file = tmp / "port";
  fs::create_directories(tmp);
  fs::remove(port_file);
  ServerProcess server({"--listen=127.0.0.1:0", "--store", "rocksdb:" + (tmp / "store").string(),
                        "--port_file=" + port_file.string(), "--map_workers=2"});
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!fs::exists(port_file) && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(fs::exists(port_file)) << server.Stderr();
  const int port = std::stoi(ReadFile(port_file));
  ASSERT_GT(port, 0);

  const std::string address = "127.0.0.1:" + std::to_string(port);
  auto channel = grpc::CreateChannel(address, grpc::InsecureChannelCredentials());
  EXPECT_EQ(testing::HealthCheck(channel), "SERVING");
  EXPECT_THAT(server.Stdout(), HasSubstr("locus-server listening on " + address + "\n"));

  server.Signal(SIGTERM);
  EXPECT_EQ(server.Wait(), 0) << server.Stderr();
  fs::remove_all(tmp);
}

TEST(LocusServerMainTest, StopsCleanlyOnSigint) {
  const fs::path port_file =
      fs::path(::testing::TempDir()) / ("port_int_" + std::to_string(getpid()));
  fs::remove(port_file);
  ServerProcess server(
      {"--listen=127.0.0.1:0", "--store=memory", "--port_file=" + port_file.string()});
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!fs::exists(port_file) && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(fs::exists(port_file)) << server.Stderr();
  server.Signal(SIGINT);
  EXPECT_EQ(server.Wait(), 0) << server.Stderr();
  fs::remove(port_file);
}

TEST(LocusServerMainTest, StopsPromptlyWhileAnIdleClientStaysConnected) {
  const fs::path port_file =
      fs::path(::testing::TempDir()) / ("port_idle_" + std::to_string(getpid()));
  fs::remove(port_file);
  ServerProcess server({"--listen=127.0.0.1:0", "--store=memory",
                        "--port_file=" + port_file.string(), "--shutdown_grace_s=20"});
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!fs::exists(port_file) && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(fs::exists(port_file)) << server.Stderr();
  auto channel = grpc::CreateChannel("127.0.0.1:" + std::to_string(std::stoi(ReadFile(port_file))),
                                     grpc::InsecureChannelCredentials());
  EXPECT_EQ(testing::HealthCheck(channel), "SERVING");
  auto stub = v1::TerrainMapService::NewStub(channel);
  // The last call is synchronous, so no client thread polls the connection
  // afterwards: gRPC's own Shutdown would wait out the whole grace for it.
  for (double resolution_m : {0.0, 0.1}) {
    grpc::ClientContext context;
    v1::MapRequest request;
    for (auto [x, y] : {std::pair{2.0, -0.5}, {3.0, -0.5}, {3.0, 0.5}, {2.0, 0.5}}) {
      v1::Point2* vertex = request.add_polygon();
      vertex->set_x_m(x);
      vertex->set_y_m(y);
    }
    request.set_resolution_m(resolution_m);
    request.set_reference_frame(v1::REFERENCE_FRAME_WORLD);
    v1::ElevationMap map;
    EXPECT_EQ(stub->GetElevationMap(&context, request, &map).ok(), resolution_m > 0);
  }
  {
    grpc::ClientContext context;
    v1::Stats stats;
    EXPECT_TRUE(stub->GetStats(&context, v1::StatsRequest(), &stats).ok());
  }
  const auto signalled = std::chrono::steady_clock::now();
  server.Signal(SIGTERM);
  EXPECT_EQ(server.Wait(), 0) << server.Stderr();
  EXPECT_LT(std::chrono::steady_clock::now() - signalled, std::chrono::seconds(3));
  fs::remove(port_file);
}

TEST(LocusServerMainTest, ASecondServerOnAPortInUseExits1NamingTheAddress) {
  const fs::path port_file =
      fs::path(::testing::TempDir()) / ("port_in_use_" + std::to_string(getpid()));
  fs::remove(port_file);
  ServerProcess first(
      {"--listen=127.0.0.1:0", "--store=memory", "--port_file=" + port_file.string()});
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!fs::exists(port_file) && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(fs::exists(port_file)) << first.Stderr();
  const std::string address = "127.0.0.1:" + std::to_string(std::stoi(ReadFile(port_file)));

  ServerProcess second({"--listen=" + address, "--store=memory"});
  const std::optional<int> second_exit = second.WaitFor(std::chrono::seconds(10));
  ASSERT_TRUE(second_exit.has_value()) << "a second server started on " << address;
  EXPECT_EQ(*second_exit, 1) << second.Stderr();
  EXPECT_THAT(second.Stderr(), HasSubstr(address));

  // Every new connection reaches the first server, which still serves.
  for (int i = 0; i < 8; ++i) {
    grpc::ChannelArguments args;
    args.SetInt("locus_test_channel", i);  // a connection of its own
    auto channel = grpc::CreateCustomChannel(address, grpc::InsecureChannelCredentials(), args);
    EXPECT_EQ(testing::HealthCheck(channel), "SERVING") << "call " << i;
  }
  first.Signal(SIGTERM);
  EXPECT_EQ(first.Wait(), 0) << first.Stderr();
  fs::remove(port_file);
}

TEST(LocusServerMainTest, UnknownFlagExitsWithCode2AndSaysWhy) {
  ServerProcess server({"--no_such_flag=1", "--store=memory"});
  EXPECT_EQ(server.Wait(), 2);
  EXPECT_THAT(server.Stderr(), HasSubstr("no_such_flag"));
}

TEST(LocusServerMainTest, BadFlagValuesExitWithCode2AndNameTheFlag) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--map_workers=many", "--store=memory"}, "--map_workers"},
      {{"--map_workers=-1", "--store=memory"}, "--map_workers"},
      {{"--map_queue=0", "--store=memory"}, "--map_queue"},
      {{"--store=floppy:/dev/fd0"}, "--store"},
      {{"--listen=nonsense", "--store=memory"}, "--listen"},
      {{"--store"}, "--store"},
      {{"positional", "--store=memory"}, "positional"},
      {{"--cache_mb=-1", "--store=memory"}, "--cache_mb"},
      {{"--cache_mb=lots", "--store=memory"}, "--cache_mb"},
      {{"--retain_mb=-5", "--store=memory"}, "--retain_mb"},
      {{"--retain_frames=-3", "--store=memory"}, "--retain_frames"},
      {{"--retain_hours=-1", "--store=memory"}, "--retain_hours"},
      {{"--retain_hours=nan", "--store=memory"}, "--retain_hours"},
      {{"--range_correction_file=/no/such/table", "--store=memory"}, "--range_correction_file"},
      {{"--leg_geometry=/no/such/legs", "--store=memory"}, "--leg_geometry"},
      {{"--watch_min_interval_ms=-1", "--store=memory"}, "--watch_min_interval_ms"},
      {{"--max_watches=0", "--store=memory"}, "--max_watches"},
  };
  for (const auto& [args, expected] : cases) {
    ServerProcess server(args);
    EXPECT_EQ(server.Wait(), 2) << args[0] << "\n" << server.Stderr();
    EXPECT_THAT(server.Stderr(), HasSubstr(expected)) << args[0];
  }
}

TEST(LocusServerMainTest, MalformedConfigFilesExitWithCode2NamingFlagFileAndLine) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("config_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const fs::path legs = dir / "legs.txt";
  std::ofstream(legs) << "LOCUS-LEG-GEOMETRY 1\nradius_m 0.08\nhip 99 0 0 0\n";
  const fs::path table = dir / "coating.bin";
  std::ofstream(table) << "LOCUS-RANGE-CORRECTION 1\nrows 2 cols 2\nshort";
  {
    ServerProcess server({"--store=memory", "--leg_geometry=" + legs.string()});
    EXPECT_EQ(server.Wait(), 2);
    EXPECT_THAT(server.Stderr(), HasSubstr("--leg_geometry: " + legs.string() + ":3: hip"));
  }
  {
    ServerProcess server({"--store=memory", "--range_correction_file=" + table.string()});
    EXPECT_EQ(server.Wait(), 2);
    EXPECT_THAT(server.Stderr(), HasSubstr("--range_correction_file"));
    EXPECT_THAT(server.Stderr(), HasSubstr(table.string()));
  }
  fs::remove_all(dir);
}

TEST(LocusServerMainTest, StorageAndPreprocessingFlagsAreAccepted) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("flags_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const fs::path legs = dir / "legs.txt";
  std::ofstream(legs) << "# the test hexapod\nLOCUS-LEG-GEOMETRY 1\nradius_m 0.08\n"
                         "hip 0 1 0.5 0\nhip 1 1 -0.5 0\nhip 2 0 0.5 0\nhip 3 0 -0.5 0\n"
                         "hip 4 -1 0.5 0\nhip 5 -1 -0.5 0\n";
  const fs::path port_file = dir / "port";
  ServerProcess server({"--listen=127.0.0.1:0", "--store=rocksdb:" + (dir / "store").string(),
                        "--port_file=" + port_file.string(), "--cache_mb=32", "--retain_mb=100",
                        "--retain_frames=1000", "--retain_hours=1.5",
                        "--leg_geometry=" + legs.string()});
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!fs::exists(port_file) && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(fs::exists(port_file)) << server.Stderr();
  EXPECT_THAT(server.Stderr(), HasSubstr("cache_mib=32"));
  server.Signal(SIGTERM);
  EXPECT_EQ(server.Wait(), 0) << server.Stderr();
  fs::remove_all(dir);
}

TEST(LocusServerMainTest, HelpListsTheFlags) {
  ServerProcess server({"--help"});
  EXPECT_EQ(server.Wait(), 0);
  EXPECT_THAT(server.Stdout(), HasSubstr("--listen"));
  EXPECT_THAT(server.Stdout(), HasSubstr("--port_file"));
  for (const char* flag : {"--cache_mb", "--retain_mb", "--retain_frames", "--retain_hours",
                           "--range_correction_file", "--leg_geometry"}) {
    EXPECT_THAT(server.Stdout(), HasSubstr(flag));
  }
}

}  // namespace
}  // namespace locus::server
