#include "tests/server/auth_test_support.h"

#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "gtest/gtest.h"
#include "server/auth/token_table.h"

namespace locus::server::testing {
namespace {

namespace fs = std::filesystem;

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Runs `command` in `dir`, its output to dir/openssl.log.
absl::Status Run(const std::string& dir, const std::string& command) {
  const std::string log = dir + "/openssl.log";
  const std::string line = absl::StrCat("cd '", dir, "' && ", command, " >>'", log, "' 2>&1");
  if (std::system(line.c_str()) != 0) {
    return absl::InternalError(absl::StrCat("'", command,
                                            "' failed (is openssl installed? "
                                            "deploy/install_deps.sh):\n",
                                            ReadAll(log)));
  }
  return absl::OkStatus();
}

void WriteText(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << text;
  }
  fs::rename(tmp, path);
}

// A key and a certificate signing request for `subject`; then the
// certificate, signed by `ca` with the extensions of `extensions`.
absl::Status MakeSignedCertificate(const std::string& dir, const std::string& name,
                                   const std::string& subject, const std::string& ca,
                                   const std::string& extensions, int serial) {
  WriteText(absl::StrCat(dir, "/", name, ".ext"), extensions);
  if (absl::Status key =
          Run(dir, absl::StrCat("openssl req -newkey ec -pkeyopt "
                                "ec_paramgen_curve:prime256v1 -nodes -keyout ",
                                name, ".key -out ", name, ".csr -subj '", subject, "'"));
      !key.ok()) {
    return key;
  }
  return Run(dir, absl::StrCat("openssl x509 -req -in ", name, ".csr -CA ", ca, ".pem -CAkey ", ca,
                               ".key -set_serial ", serial, " -days 1 -out ", name,
                               ".pem -extfile ", name, ".ext"));
}

absl::Status MakeCa(const std::string& dir, const std::string& name, const std::string& cn) {
  return Run(dir, absl::StrCat("openssl req -x509 -newkey ec -pkeyopt "
                               "ec_paramgen_curve:prime256v1 -nodes -days 1 -keyout ",
                               name, ".key -out ", name, ".pem -subj '/CN=", cn,
                               "' -addext basicConstraints=critical,CA:TRUE -addext "
                               "keyUsage=critical,keyCertSign,cRLSign"));
}

}  // namespace

std::string MakeAuthTestDir() {
  static std::atomic<int> counter{0};
  const fs::path dir =
      fs::path(::testing::TempDir()) / absl::StrCat("locus_auth_", getpid(), "_", counter++);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

absl::StatusOr<TestPki> MakeTestPki(const std::string& dir) {
  constexpr char kServerExtensions[] =
      "subjectAltName=IP:127.0.0.1,DNS:localhost\nbasicConstraints=CA:FALSE\n"
      "keyUsage=digitalSignature\nextendedKeyUsage=serverAuth\n";
  constexpr char kClientExtensions[] =
      "basicConstraints=CA:FALSE\nkeyUsage=digitalSignature\nextendedKeyUsage=clientAuth\n";
  for (const absl::Status& step : {
           MakeCa(dir, "ca", "Locus Test CA"),
           MakeCa(dir, "other_ca", "Other Test CA"),
           MakeSignedCertificate(dir, "server", "/CN=localhost", "ca", kServerExtensions, 1),
           MakeSignedCertificate(dir, "client", "/CN=test-client", "ca", kClientExtensions, 2),
           MakeSignedCertificate(dir, "other_client", "/CN=other-client", "other_ca",
                                 kClientExtensions, 3),
           MakeSignedCertificate(dir, "other_server", "/CN=localhost", "other_ca",
                                 kServerExtensions, 4),
       }) {
    if (!step.ok()) return step;
  }
  const auto path = [&](const char* file) { return absl::StrCat(dir, "/", file); };
  return TestPki{
      .ca_cert = path("ca.pem"),
      .server_cert = path("server.pem"),
      .server_key = path("server.key"),
      .client_cert = path("client.pem"),
      .client_key = path("client.key"),
      .other_ca_cert = path("other_ca.pem"),
      .other_client_cert = path("other_client.pem"),
      .other_client_key = path("other_client.key"),
      .other_server_cert = path("other_server.pem"),
      .other_server_key = path("other_server.key"),
  };
}

std::string NewToken() {
  std::random_device random;
  std::string token;
  for (int i = 0; i < 8; ++i) absl::StrAppendFormat(&token, "%08x", random());
  return token;
}

void WriteTokenFile(const std::string& path, const std::vector<TestToken>& tokens) {
  std::string text = absl::StrCat(auth::kTokenFileMagic, "\n# written by a test\n");
  for (const TestToken& token : tokens) {
    absl::StrAppend(&text, token.name, " ", auth::HashToken(token.token), " ", token.grant, "\n");
  }
  WriteText(path, text);
}

void WriteClientTokenFile(const std::string& path, const std::string& token) {
  WriteText(path, token + "\n");
}

std::unique_ptr<LocusServer> StartServerWithTokens(const std::string& token_file) {
  ServerOptions options;
  options.listen_address = "127.0.0.1:0";
  options.store_spec = "memory";
  options.token_file = token_file;
  absl::StatusOr<std::unique_ptr<LocusServer>> server = LocusServer::Start(options);
  EXPECT_TRUE(server.ok()) << server.status();
  return server.ok() ? *std::move(server) : nullptr;
}

std::unique_ptr<client::TerrainMapClient> ClientWithToken(const std::string& address,
                                                          const std::string& token) {
  client::ClientOptions options;
  options.security.bearer_token = token;
  return client::TerrainMapClient::Connect(address, options).value();
}

}  // namespace locus::server::testing
