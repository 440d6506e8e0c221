#ifndef LOCUS_CLIENT_COMMAND_LINE_H_
#define LOCUS_CLIENT_COMMAND_LINE_H_

// The client programs' connection flags (locus-console, locus-bridge,
// locus-load, locus-planner); the rest of their command line is
// program/command_line.h.

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "client/client_credentials.h"
#include "client/terrain_map_client.h"
#include "program/command_line.h"

namespace locus::client {

// Exit codes of the programs (program/command_line.h).
using program::kExitFailure;
using program::kExitOk;
using program::kExitUsage;

// The connection flags every client program shares, defined once here
// (client/command_line.cc: list it in the program's help flags):
//   --tls_ca FILE      PEM CA of the server's certificate: TLS
//   --tls_cert FILE    PEM client certificate, for a server asking for mutual TLS
//   --tls_key FILE     its PEM private key
//   --token_file FILE  a file holding the bearer token sent with every call
// read into ClientOptions::security. INVALID_ARGUMENT naming the flag (see
// LoadClientSecurity).
absl::StatusOr<ClientSecurity> ClientSecurityFromFlags();

// TerrainMapClient::Connect(address) with the connection flags.
// INVALID_ARGUMENT starting with the flag's name ("--server: ", "--tls_ca: ",
// ...) when they are bad. From then on gRPC's own messages (errors by
// default) are the program's log events "grpc", so that with
// --log_format=json stderr stays JSON.
absl::StatusOr<std::unique_ptr<TerrainMapClient>> ConnectWithFlags(const std::string& address);

// " [--tls_ca FILE] [--tls_cert FILE --tls_key FILE] [--token_file FILE]",
// for the programs' usage lines.
inline constexpr char kClientSecurityUsage[] =
    " [--tls_ca FILE] [--tls_cert FILE --tls_key FILE] [--token_file FILE]";

}  // namespace locus::client

#endif  // LOCUS_CLIENT_COMMAND_LINE_H_
