#ifndef LOCUS_TESTS_SERVER_AUTH_TEST_SUPPORT_H_
#define LOCUS_TESTS_SERVER_AUTH_TEST_SUPPORT_H_

// Certificates and token files for the TLS and token tests, made at test
// time: certificates by the openssl program (Debian package openssl,
// deploy/install_deps.sh), tokens fresh and random.

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "client/terrain_map_client.h"
#include "server/locus_server.h"

namespace locus::server::testing {

// A fresh directory under gtest's TempDir.
std::string MakeAuthTestDir();

// PEM files (paths) of two unrelated certificate authorities and what they
// signed. ECDSA P-256, valid for a day.
struct TestPki {
  std::string ca_cert;      // "Locus Test CA"
  std::string server_cert;  // by ca: CN localhost, SAN IP:127.0.0.1, DNS:localhost; serverAuth
  std::string server_key;
  std::string client_cert;  // by ca: clientAuth
  std::string client_key;
  std::string other_ca_cert;      // "Other Test CA"
  std::string other_client_cert;  // by other_ca: clientAuth
  std::string other_client_key;
  std::string other_server_cert;  // by other_ca: like server_cert
  std::string other_server_key;
};

// Makes the PKI in `dir`; INTERNAL with openssl's output when it fails.
absl::StatusOr<TestPki> MakeTestPki(const std::string& dir);

// A random 32-byte token, hex.
std::string NewToken();

// One token of a token file: its name, the token itself, and the grant
// fields ("roles=ingest sources=A").
struct TestToken {
  std::string name;
  std::string token;
  std::string grant;
};

// Writes a LOCUS-TOKENS 1 file of `tokens` (hashed) to `path`, replacing
// it atomically (so a server rereading it never sees half a file).
void WriteTokenFile(const std::string& path, const std::vector<TestToken>& tokens);
// Writes `token` alone to `path`, for the programs' --token_file.
void WriteClientTokenFile(const std::string& path, const std::string& token);

// A server in-process on 127.0.0.1:0 (plaintext, memory store) asking for
// the tokens of `token_file`.
std::unique_ptr<LocusServer> StartServerWithTokens(const std::string& token_file);
// A client of `address` sending `token` (none when empty), plaintext.
std::unique_ptr<client::TerrainMapClient> ClientWithToken(const std::string& address,
                                                          const std::string& token);

}  // namespace locus::server::testing

#endif  // LOCUS_TESTS_SERVER_AUTH_TEST_SUPPORT_H_
