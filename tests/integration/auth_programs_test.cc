// Who may do what, through the real programs: locus-server (TLS, a token
// file, SIGHUP), locus-bridge, locus-console and locus-load with the shared
// connection flags. Certificates are made by openssl at test time.

#include <signal.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "client/terrain_map_client.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/integration/child_process.h"
#include "tests/server/auth_test_support.h"
#include "tests/support/status_matchers.h"

#if !defined(LOCUS_SERVER_PATH) || !defined(LOCUS_BRIDGE_PATH) || !defined(LOCUS_CONSOLE_PATH) || \
    !defined(LOCUS_LOAD_PATH)
#error "the programs' paths must be defined"
#endif

namespace locus {
namespace {

using ::locus::testing::IsOk;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

class AuthPrograms : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = server::testing::MakeAuthTestDir();
    absl::StatusOr<server::testing::TestPki> pki = server::testing::MakeTestPki(dir_);
    ASSERT_THAT(pki, IsOk());
    pki_ = *std::move(pki);
    token_file_ = dir_ + "/tokens";
    server_log_ = dir_ + "/server.log";
    client_log_ = dir_ + "/clients.log";
  }

  // Starts locus-server with TLS and the token file on 127.0.0.1; its address.
  std::string StartServer() {
    const std::string port_file = dir_ + "/port";
    auto server = testing::ChildProcess::Start(
        LOCUS_SERVER_PATH,
        {"--listen", "127.0.0.1:0", "--store", "memory", "--port_file", port_file, "--tls_cert",
         pki_.server_cert, "--tls_key", pki_.server_key, "--token_file", token_file_},
        server_log_);
    EXPECT_THAT(server, IsOk());
    if (!server.ok()) return "";
    server_.emplace(*std::move(server));
    auto port = testing::WaitForPortFile(port_file, absl::Seconds(30));
    EXPECT_THAT(port, IsOk());
    return port.ok() ? absl::StrCat("127.0.0.1:", *port) : "";
  }

  // Starts locus-server with TLS on copies of the server's pair (live.pem,
  // live.key in dir_), no token file, $TMPDIR set to `tmpdir`; its address.
  std::string StartTlsServer(const std::string& tmpdir) {
    live_cert_ = dir_ + "/live.pem";
    live_key_ = dir_ + "/live.key";
    CopyOver(pki_.server_cert, live_cert_);
    CopyOver(pki_.server_key, live_key_);
    const std::string port_file = dir_ + "/port";
    auto server = testing::ChildProcess::Start(
        "/usr/bin/env",
        {"TMPDIR=" + tmpdir, LOCUS_SERVER_PATH, "--listen", "127.0.0.1:0", "--store", "memory",
         "--port_file", port_file, "--tls_cert", live_cert_, "--tls_key", live_key_},
        server_log_);
    EXPECT_THAT(server, IsOk());
    if (!server.ok()) return "";
    server_.emplace(*std::move(server));
    auto port = testing::WaitForPortFile(port_file, absl::Seconds(30));
    EXPECT_THAT(port, IsOk()) << testing::ReadFile(server_log_);
    return port.ok() ? absl::StrCat("127.0.0.1:", *port) : "";
  }

  static void CopyOver(const std::string& from, const std::string& to) {
    std::ofstream(to, std::ios::trunc) << testing::ReadFile(from);
  }

  // Whether a new TLS connection trusting only `ca_file` gets an answer to
  // GetStats within `wait` (a reload is served within about a second).
  static bool ServedWithin(const std::string& address, const std::string& ca_file,
                           absl::Duration wait) {
    client::ClientOptions options;
    options.security.tls_ca_pem = testing::ReadFile(ca_file);
    const absl::Time deadline = absl::Now() + wait;
    do {
      auto client = client::TerrainMapClient::Connect(address, options);
      if (client.ok() && (*client)->GetStats(absl::Seconds(5)).ok()) return true;
      absl::SleepFor(absl::Milliseconds(100));
    } while (absl::Now() < deadline);
    return false;
  }

  // Replaces the live pair by the other CA's, sends SIGHUP and waits for the
  // server to log that it reread the TLS files.
  void ReloadTheOtherPair() {
    CopyOver(pki_.other_server_cert, live_cert_);
    CopyOver(pki_.other_server_key, live_key_);
    server_->Signal(SIGHUP);
    const absl::Time deadline = absl::Now() + absl::Seconds(10);
    while (testing::ReadFile(server_log_).find("SIGHUP: --tls_cert") == std::string::npos &&
           absl::Now() < deadline) {
      absl::SleepFor(absl::Milliseconds(50));
    }
    EXPECT_THAT(testing::ReadFile(server_log_), HasSubstr("reread: new connections get them"));
  }

  // A client token file holding `token`.
  std::string ClientTokenFile(const std::string& name, const std::string& token) {
    const std::string path = absl::StrCat(dir_, "/", name, ".token");
    server::testing::WriteClientTokenFile(path, token);
    return path;
  }

  // Runs a program with the connection flags (TLS, the token in `token_file`).
  int Run(const char* program, std::vector<std::string> args, const std::string& token_file) {
    for (const std::string& flag :
         {std::string("--tls_ca"), pki_.ca_cert, std::string("--token_file"), token_file}) {
      args.push_back(flag);
    }
    auto code = testing::RunProgram(program, args, client_log_, absl::Seconds(120));
    EXPECT_THAT(code, IsOk());
    return code.ok() ? *code : -1;
  }

  int RunBridge(const std::string& address, const std::string& source_id,
                const std::string& token_file) {
    return Run(LOCUS_BRIDGE_PATH,
               {"--server", address, "--source", "sim", "--scenario", "obstacle-course", "--steps",
                "2", "--source-id", source_id, "--max-attempts", "1"},
               token_file);
  }

  int RunConsole(const std::string& address, const std::string& token_file) {
    return Run(LOCUS_CONSOLE_PATH,
               {"map", "--server", address, "--frame", "world", "--polygon",
                "1.5,-2;6,-2;6,2;1.5,2", "--resolution", "0.2", "--png", dir_ + "/map.png"},
               token_file);
  }

  // Sends SIGHUP and waits for the server to say what became of it.
  void Reload(const std::string& expected) {
    const int before = reloads_++;
    server_->Signal(SIGHUP);
    // Each SIGHUP logs one "SIGHUP: --token_file" line (and one of the TLS
    // files); wait for this one's.
    constexpr char kTokensLine[] = "SIGHUP: --token_file";
    const absl::Time deadline = absl::Now() + absl::Seconds(10);
    int seen = 0;
    while (absl::Now() < deadline) {
      const std::string log = testing::ReadFile(server_log_);
      seen = 0;
      for (std::size_t at = log.find(kTokensLine); at != std::string::npos;
           at = log.find(kTokensLine, at + 1)) {
        ++seen;
      }
      if (seen > before) break;
      absl::SleepFor(absl::Milliseconds(50));
    }
    ASSERT_GT(seen, before) << "no reload logged";
    EXPECT_THAT(testing::ReadFile(server_log_), HasSubstr(expected));
  }

  std::string dir_;
  server::testing::TestPki pki_;
  std::string token_file_;
  std::string server_log_;
  std::string client_log_;
  std::optional<testing::ChildProcess> server_;
  int reloads_ = 0;
  std::string live_cert_;
  std::string live_key_;
};

TEST_F(AuthPrograms, ANonLoopbackListenWithoutTlsExitsTwoSayingWhy) {
  auto code = testing::RunProgram(LOCUS_SERVER_PATH, {"--listen", "0.0.0.0:0", "--store", "memory"},
                                  server_log_, absl::Seconds(30));
  ASSERT_THAT(code, IsOk());
  EXPECT_EQ(*code, 2);
  EXPECT_THAT(testing::ReadFile(server_log_),
              AllOf(HasSubstr("--listen: '0.0.0.0:0' is not a loopback address"),
                    HasSubstr("--tls_cert"), HasSubstr("--insecure_listen_anywhere")));
}

TEST_F(AuthPrograms, InsecureListenAnywhereIsTheExplicitWayOut) {
  const std::string port_file = dir_ + "/port";
  auto server = testing::ChildProcess::Start(LOCUS_SERVER_PATH,
                                             {"--listen", "0.0.0.0:0", "--insecure_listen_anywhere",
                                              "--store", "memory", "--port_file", port_file},
                                             server_log_);
  ASSERT_THAT(server, IsOk());
  EXPECT_THAT(testing::WaitForPortFile(port_file, absl::Seconds(30)), IsOk());
  server->Signal(SIGTERM);
  auto code = server->Wait(absl::Seconds(20));
  ASSERT_THAT(code, IsOk());
  EXPECT_EQ(*code, 0);
}

TEST_F(AuthPrograms, HashTokenPrintsTheSha256OfTheToken) {
  const std::string token = server::testing::NewToken();
  const std::string out = dir_ + "/hash";
  const std::string command =
      absl::StrCat("printf '%s\\n' ", token, " | ", LOCUS_SERVER_PATH, " --hash_token >", out,
                   " && printf %s ", token, " | sha256sum >", out, ".sha256sum");
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  const std::string hex = testing::ReadFile(out + ".sha256sum").substr(0, 64);
  EXPECT_EQ(testing::ReadFile(out), "sha256:" + hex + "\n");
}

TEST_F(AuthPrograms, TokensGateTheProgramsAndSighupRereadsThemAndNoTokenIsLogged) {
  const std::string robot = server::testing::NewToken();
  const std::string viewer = server::testing::NewToken();
  server::testing::WriteTokenFile(token_file_, {{"robot-a", robot, "roles=ingest sources=A"},
                                                {"viewer", viewer, "roles=read"}});
  const std::string address = StartServer();
  ASSERT_FALSE(address.empty());
  const std::string robot_file = ClientTokenFile("robot", robot);
  const std::string viewer_file = ClientTokenFile("viewer", viewer);

  // The bridge writes its own source over TLS; not another one.
  EXPECT_EQ(RunBridge(address, "A", robot_file), 0);
  EXPECT_EQ(RunBridge(address, "B", robot_file), 1);
  EXPECT_THAT(testing::ReadFile(client_log_),
              HasSubstr("PERMISSION_DENIED: frame.source_id: token 'robot-a' may not write "
                        "source 'B'"));
  // The viewer reads maps; the robot's token may not.
  EXPECT_EQ(RunConsole(address, viewer_file), 0);
  EXPECT_EQ(RunConsole(address, robot_file), 1);
  EXPECT_THAT(testing::ReadFile(client_log_),
              HasSubstr("GetElevationMap: needs role read; token 'robot-a' has ingest"));
  // locus-load counts each answer's code: all OK for the viewer, all
  // refused for the robot.
  const std::vector<std::string> load = {
      "--server",   address, "--concurrency", "1",
      "--requests", "3",     "--region",      "1.5,-2;6,-2;6,2;1.5,2"};
  EXPECT_EQ(Run(LOCUS_LOAD_PATH, load, viewer_file), 0);
  EXPECT_THAT(testing::ReadFile(client_log_), HasSubstr("[OK] 3"));
  EXPECT_EQ(Run(LOCUS_LOAD_PATH, load, robot_file), 0);
  EXPECT_THAT(testing::ReadFile(client_log_), HasSubstr("[PERMISSION_DENIED] 3"));

  // SIGHUP: a new viewer token works, the removed one no longer does.
  const std::string viewer2 = server::testing::NewToken();
  server::testing::WriteTokenFile(token_file_, {{"robot-a", robot, "roles=ingest sources=A"},
                                                {"viewer-2", viewer2, "roles=read"}});
  Reload("--token_file reread, 2 tokens");
  const std::string viewer2_file = ClientTokenFile("viewer2", viewer2);
  EXPECT_EQ(RunConsole(address, viewer2_file), 0);
  EXPECT_EQ(RunConsole(address, viewer_file), 1);
  EXPECT_THAT(testing::ReadFile(client_log_),
              HasSubstr("UNAUTHENTICATED: GetElevationMap: the bearer token is not one this "
                        "server accepts"));

  // A broken file on SIGHUP keeps the tokens before and says why.
  {
    std::ofstream out(token_file_, std::ios::trunc);
    out << "LOCUS-TOKENS 1\nviewer-2 " << viewer2 << " roles=read\n";  // the token, not its hash
  }
  Reload("--token_file not reloaded, the tokens before stay: " + token_file_ + ":2:");
  EXPECT_EQ(RunConsole(address, viewer2_file), 0);

  server_->Signal(SIGTERM);
  auto code = server_->Wait(absl::Seconds(20));
  ASSERT_THAT(code, IsOk());
  EXPECT_EQ(*code, 0);
  // The server logged the refusals, and no token, even the one written
  // into the broken file.
  const std::string log = testing::ReadFile(server_log_);
  EXPECT_THAT(log, HasSubstr("refused a call from"));
  for (const std::string& token : {robot, viewer, viewer2}) {
    EXPECT_THAT(log, Not(HasSubstr(token)));
  }
}

TEST_F(AuthPrograms, APlaintextClientOfATlsServerFails) {
  server::testing::WriteTokenFile(token_file_, {});
  const std::string address = StartServer();
  ASSERT_FALSE(address.empty());
  auto code = testing::RunProgram(
      LOCUS_CONSOLE_PATH,
      {"map", "--server", address, "--frame", "world", "--polygon", "0,0;1,0;1,1", "--resolution",
       "0.2", "--png", dir_ + "/map.png", "--deadline-s", "5"},
      client_log_, absl::Seconds(60));
  ASSERT_THAT(code, IsOk());
  EXPECT_EQ(*code, 1);
  EXPECT_THAT(testing::ReadFile(client_log_), HasSubstr("UNAVAILABLE"));
}

// The TLS files served are kept in memory, not copied under $TMPDIR: a
// $TMPDIR no directory can be made in (a regular file, so not even root can)
// neither stops TLS nor its reload on SIGHUP.
TEST_F(AuthPrograms, TlsIsServedAndReloadedWithATmpdirNothingCanBeWrittenIn) {
  const std::string tmpdir = dir_ + "/not-a-directory";
  std::ofstream(tmpdir) << "a file\n";
  const std::string address = StartTlsServer(tmpdir);
  ASSERT_FALSE(address.empty()) << testing::ReadFile(server_log_);
  EXPECT_TRUE(ServedWithin(address, pki_.ca_cert, absl::Seconds(20)));

  ReloadTheOtherPair();
  EXPECT_TRUE(ServedWithin(address, pki_.other_ca_cert, absl::Seconds(20)))
      << "no new connection got the reloaded certificate";
  server_->Signal(SIGTERM);
  auto code = server_->Wait(absl::Seconds(20));
  ASSERT_THAT(code, IsOk());
  EXPECT_EQ(*code, 0);
}

// A server killed with SIGKILL (no clean-up) after a reload leaves no file
// holding either private key it served under its $TMPDIR.
TEST_F(AuthPrograms, AKilledTlsServerLeavesNoCopyOfItsKeyUnderTmpdir) {
  const std::string tmpdir = dir_ + "/tmp";
  std::filesystem::create_directory(tmpdir);
  const std::string address = StartTlsServer(tmpdir);
  ASSERT_FALSE(address.empty()) << testing::ReadFile(server_log_);
  EXPECT_TRUE(ServedWithin(address, pki_.ca_cert, absl::Seconds(20)));
  ReloadTheOtherPair();
  EXPECT_TRUE(ServedWithin(address, pki_.other_ca_cert, absl::Seconds(20)));

  server_->Signal(SIGKILL);
  auto code = server_->Wait(absl::Seconds(20));
  ASSERT_THAT(code, IsOk());
  EXPECT_EQ(*code, 128 + SIGKILL);
  // A key's base64 body, without its PEM armour, wherever it may be.
  const auto body = [](const std::string& pem) {
    const std::size_t start = pem.find("-----\n") + 6;
    return pem.substr(start, pem.find("\n-----END") - start);
  };
  const std::vector<std::string> keys = {body(testing::ReadFile(pki_.server_key)),
                                         body(testing::ReadFile(pki_.other_server_key))};
  for (const std::string& key : keys) ASSERT_GT(key.size(), 100u) << "not a key's body: " << key;
  int files = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(tmpdir)) {
    if (!entry.is_regular_file()) continue;
    ++files;
    const std::string text = testing::ReadFile(entry.path().string());
    for (const std::string& key : keys) {
      EXPECT_THAT(text, Not(HasSubstr(key))) << entry.path() << " holds a private key";
    }
  }
  EXPECT_EQ(files, 0) << "the server left files under its $TMPDIR";
}

}  // namespace
}  // namespace locus
