// TLS on the listening port: certificates made by openssl at test time,
// the real server in-process on TCP loopback, the real client library.

#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "absl/time/clock.h"
#include "client/terrain_map_client.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/auth/listen_security.h"
#include "server/auth/tls_identity.h"
#include "server/locus_server.h"
#include "tests/server/auth_test_support.h"
#include "tests/support/status_matchers.h"

namespace locus::server {
namespace {

using ::locus::server::auth::TlsIdentity;

using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;
using ::testing::AllOf;
using ::testing::AnyOf;
using ::testing::HasSubstr;

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

class TlsListener : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    absl::StatusOr<testing::TestPki> pki = testing::MakeTestPki(testing::MakeAuthTestDir());
    ASSERT_TRUE(pki.ok()) << pki.status();
    pki_ = new testing::TestPki(*std::move(pki));
  }
  static void TearDownTestSuite() { delete pki_; }

  std::unique_ptr<LocusServer> StartServer(bool mutual) {
    ServerOptions options;
    options.listen_address = "127.0.0.1:0";
    options.store_spec = "memory";
    options.tls.cert_file = pki_->server_cert;
    options.tls.key_file = pki_->server_key;
    if (mutual) options.tls.client_ca_file = pki_->ca_cert;
    absl::StatusOr<std::unique_ptr<LocusServer>> server = LocusServer::Start(options);
    EXPECT_THAT(server, IsOk());
    return server.ok() ? *std::move(server) : nullptr;
  }

  // GetStats from a client with these PEM files (empty: none).
  absl::Status GetStats(const LocusServer& server, const std::string& ca_file,
                        const std::string& cert_file = "", const std::string& key_file = "") {
    client::ClientOptions options;
    if (!ca_file.empty()) options.security.tls_ca_pem = ReadAll(ca_file);
    if (!cert_file.empty()) options.security.tls_cert_pem = ReadAll(cert_file);
    if (!key_file.empty()) options.security.tls_key_pem = ReadAll(key_file);
    auto client = client::TerrainMapClient::Connect(server.address(), options);
    if (!client.ok()) return client.status();
    return (*client)->GetStats(absl::Seconds(5)).status();
  }

  static testing::TestPki* pki_;
};

testing::TestPki* TlsListener::pki_ = nullptr;

// A refused handshake shows as UNAVAILABLE (the channel never connects).
const auto kRefusedConnection = StatusIs(absl::StatusCode::kUnavailable);

TEST_F(TlsListener, AClientTrustingTheServersCaIsServed) {
  auto server = StartServer(/*mutual=*/false);
  ASSERT_NE(server, nullptr);
  EXPECT_THAT(GetStats(*server, pki_->ca_cert), IsOk());
}

TEST_F(TlsListener, PlaintextToATlsServerIsRefused) {
  auto server = StartServer(/*mutual=*/false);
  ASSERT_NE(server, nullptr);
  EXPECT_THAT(GetStats(*server, ""), kRefusedConnection);
}

TEST_F(TlsListener, AClientTrustingAnotherCaRefusesTheServer) {
  auto server = StartServer(/*mutual=*/false);
  ASSERT_NE(server, nullptr);
  EXPECT_THAT(GetStats(*server, pki_->other_ca_cert), kRefusedConnection);
}

TEST_F(TlsListener, MutualTlsServesAClientWithACertificateOfItsCa) {
  auto server = StartServer(/*mutual=*/true);
  ASSERT_NE(server, nullptr);
  EXPECT_THAT(GetStats(*server, pki_->ca_cert, pki_->client_cert, pki_->client_key), IsOk());
}

TEST_F(TlsListener, MutualTlsRefusesAClientWithoutACertificate) {
  auto server = StartServer(/*mutual=*/true);
  ASSERT_NE(server, nullptr);
  EXPECT_THAT(GetStats(*server, pki_->ca_cert), kRefusedConnection);
}

TEST_F(TlsListener, MutualTlsRefusesACertificateOfAnotherCa) {
  auto server = StartServer(/*mutual=*/true);
  ASSERT_NE(server, nullptr);
  EXPECT_THAT(GetStats(*server, pki_->ca_cert, pki_->other_client_cert, pki_->other_client_key),
              kRefusedConnection);
}

TEST_F(TlsListener, BadTlsFilesAreRefusedNamingTheFlag) {
  ServerOptions options;
  options.listen_address = "127.0.0.1:0";
  options.store_spec = "memory";
  options.tls.cert_file = pki_->server_cert;
  options.tls.key_file = pki_->client_key;  // another certificate's key
  EXPECT_THAT(LocusServer::Start(options),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       AllOf(HasSubstr("--tls_key"), HasSubstr("is not the key of"))));
  options.tls.key_file = pki_->server_cert;  // a certificate, not a key
  EXPECT_THAT(LocusServer::Start(options),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--tls_key")));
  options.tls.key_file = pki_->server_key;
  options.tls.cert_file = pki_->server_key;  // a key, not a certificate
  EXPECT_THAT(LocusServer::Start(options),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       HasSubstr("--tls_cert: '" + pki_->server_key + "' holds no PEM")));
  options.tls.cert_file = "/nonexistent/server.pem";
  EXPECT_THAT(LocusServer::Start(options),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--tls_cert: cannot read")));
  options.tls.cert_file = pki_->server_cert;
  options.tls.client_ca_file = "/nonexistent/ca.pem";
  EXPECT_THAT(LocusServer::Start(options),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--tls_client_ca")));
}

// Copies `from` over `to` (not atomically: the server must not mind).
void CopyOver(const std::string& from, const std::string& to) {
  std::ofstream(to, std::ios::trunc) << ReadAll(from);
}

// A server started on copies of the server's certificate and key, which
// the test then replaces by the other CA's pair.
class TlsReload : public TlsListener {
 protected:
  void SetUp() override {
    dir_ = testing::MakeAuthTestDir();
    options_.listen_address = "127.0.0.1:0";
    options_.store_spec = "memory";
    options_.tls.cert_file = dir_ + "/live.pem";
    options_.tls.key_file = dir_ + "/live.key";
    CopyOver(pki_->server_cert, options_.tls.cert_file);
    CopyOver(pki_->server_key, options_.tls.key_file);
    absl::StatusOr<std::unique_ptr<LocusServer>> server = LocusServer::Start(options_);
    ASSERT_THAT(server, IsOk());
    server_ = *std::move(server);
  }

  // Whether a new connection trusting only `ca_file` is served within
  // `wait` (a reload is served within TlsIdentity::kRefreshSeconds).
  bool ServedWithin(const std::string& ca_file, absl::Duration wait) {
    const absl::Time deadline = absl::Now() + wait;
    while (!GetStats(*server_, ca_file).ok()) {
      if (absl::Now() > deadline) return false;
      absl::SleepFor(absl::Milliseconds(100));
    }
    return true;
  }

  std::string dir_;
  ServerOptions options_;
  std::unique_ptr<LocusServer> server_;
};

TEST_F(TlsReload, AfterTheFilesAreReplacedAndReloadedNewConnectionsGetTheNewCertificate) {
  EXPECT_THAT(GetStats(*server_, pki_->ca_cert), IsOk());
  EXPECT_THAT(GetStats(*server_, pki_->other_ca_cert), kRefusedConnection);

  CopyOver(pki_->other_server_cert, options_.tls.cert_file);
  CopyOver(pki_->other_server_key, options_.tls.key_file);
  ASSERT_THAT(server_->ReloadTls(), IsOk());
  EXPECT_TRUE(ServedWithin(pki_->other_ca_cert, absl::Seconds(20)))
      << "no new connection got the new certificate";
  EXPECT_THAT(GetStats(*server_, pki_->ca_cert), kRefusedConnection) << "the old one is gone";

  // And back, a second reload.
  CopyOver(pki_->server_cert, options_.tls.cert_file);
  CopyOver(pki_->server_key, options_.tls.key_file);
  ASSERT_THAT(server_->ReloadTls(), IsOk());
  EXPECT_TRUE(ServedWithin(pki_->ca_cert, absl::Seconds(20)));
}

TEST_F(TlsReload, AReplacedPairThatDoesNotMatchIsRefusedAndTheCertificateBeforeStays) {
  // Half replaced: the new certificate with the old key.
  CopyOver(pki_->other_server_cert, options_.tls.cert_file);
  EXPECT_THAT(server_->ReloadTls(),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("is not the key of")));
  // Longer than the watcher's refresh: what it serves has not moved.
  absl::SleepFor(absl::Seconds(3 * TlsIdentity::kRefreshSeconds));
  EXPECT_THAT(GetStats(*server_, pki_->ca_cert), IsOk());
  EXPECT_THAT(GetStats(*server_, pki_->other_ca_cert), kRefusedConnection);
}

TEST_F(TlsListener, ReloadingWithoutTlsIsAFailedPrecondition) {
  ServerOptions options;
  options.listen_address = "127.0.0.1:0";
  options.store_spec = "memory";
  absl::StatusOr<std::unique_ptr<LocusServer>> server = LocusServer::Start(options);
  ASSERT_THAT(server, IsOk());
  EXPECT_THAT((*server)->ReloadTls(), StatusIs(absl::StatusCode::kFailedPrecondition));
}

TEST(ListenSecurity, LoopbackAddressesAreTold) {
  for (const char* address :
       {"127.0.0.1:50051", "127.1.2.3:0", "[::1]:50051", "localhost:1", "LOCALHOST:1",
        "[::ffff:127.0.0.1]:5", "unix:/tmp/locus.sock", "unix-abstract:locus"}) {
    EXPECT_TRUE(auth::IsLoopbackListenAddress(address)) << address;
  }
  for (const char* address : {"0.0.0.0:50051", "[::]:50051", ":50051", "192.168.1.2:50051",
                              "10.0.0.1:1", "robot.local:50051", "[::ffff:10.0.0.1]:5",
                              "128.0.0.1:1", "[::1:50051", "vsock:3:50051", "50051"}) {
    EXPECT_FALSE(auth::IsLoopbackListenAddress(address)) << address;
  }
}

TEST(ListenSecurity, BeyondLoopbackNeedsTlsAndPeerAuthenticationOrTheInsecureFlag) {
  ServerOptions options;
  options.listen_address = "0.0.0.0:50051";
  EXPECT_THAT(auth::CheckListenSecurity(options),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       AllOf(HasSubstr("--listen: '0.0.0.0:50051' is not a loopback address"),
                             HasSubstr("no TLS"), HasSubstr("--insecure_listen_anywhere"))));
  options.token_file = "tokens";  // tokens in plaintext are no better
  EXPECT_THAT(auth::CheckListenSecurity(options),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("no TLS")));
  options.token_file.clear();
  options.tls.cert_file = "server.pem";
  options.tls.key_file = "server.key";
  EXPECT_THAT(auth::CheckListenSecurity(options),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       AllOf(HasSubstr("no peer is authenticated"), HasSubstr("--token_file"))));
  options.token_file = "tokens";
  EXPECT_THAT(auth::CheckListenSecurity(options), IsOk());
  options.token_file.clear();
  options.tls.client_ca_file = "ca.pem";
  EXPECT_THAT(auth::CheckListenSecurity(options), IsOk());

  ServerOptions insecure;
  insecure.listen_address = "0.0.0.0:50051";
  insecure.insecure_listen_anywhere = true;
  EXPECT_THAT(auth::CheckListenSecurity(insecure), IsOk());
}

TEST(ListenSecurity, HalfATlsConfigurationIsRefused) {
  ServerOptions options;
  options.tls.cert_file = "server.pem";
  EXPECT_THAT(auth::CheckListenSecurity(options),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("give both")));
  options.tls.cert_file.clear();
  options.tls.client_ca_file = "ca.pem";
  EXPECT_THAT(auth::CheckListenSecurity(options),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--tls_client_ca")));
}

}  // namespace
}  // namespace locus::server
