#include "client/command_line.h"

#include "absl/flags/flag.h"
#include "absl/strings/str_cat.h"
#include "program/grpc_log.h"
#include "program/logging.h"

ABSL_FLAG(std::string, tls_ca, "",
          "PEM CA certificate(s) of the server's certificate: connect with TLS (empty: plaintext)");
ABSL_FLAG(std::string, tls_cert, "",
          "PEM client certificate chain, for a server that asks for mutual TLS (with --tls_key)");
ABSL_FLAG(std::string, tls_key, "", "PEM private key of --tls_cert");
ABSL_FLAG(std::string, token_file, "",
          "file holding the bearer token sent with every call (the token itself; the server "
          "keeps only its hash)");

namespace locus::client {
absl::StatusOr<ClientSecurity> ClientSecurityFromFlags() {
  return LoadClientSecurity(ClientSecurityFiles{
      .tls_ca = absl::GetFlag(FLAGS_tls_ca),
      .tls_cert = absl::GetFlag(FLAGS_tls_cert),
      .tls_key = absl::GetFlag(FLAGS_tls_key),
      .token_file = absl::GetFlag(FLAGS_token_file),
  });
}

absl::StatusOr<std::unique_ptr<TerrainMapClient>> ConnectWithFlags(const std::string& address) {
  program::LogGrpcMessages();
  absl::StatusOr<ClientSecurity> security = ClientSecurityFromFlags();
  if (!security.ok()) return security.status();
  ClientOptions options;
  options.security = *std::move(security);
  absl::StatusOr<std::unique_ptr<TerrainMapClient>> client =
      TerrainMapClient::Connect(address, options);
  if (!client.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("--server: ", client.status().message()));
  }
  return client;
}

}  // namespace locus::client
