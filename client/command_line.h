#ifndef LOCUS_CLIENT_COMMAND_LINE_H_
#define LOCUS_CLIENT_COMMAND_LINE_H_

// Helpers shared by the Locus programs (locus-console, locus-bridge) for
// their command lines.

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "client/client_credentials.h"
#include "client/terrain_map_client.h"

namespace locus::client {

// Exit codes of the programs.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;  // an RPC or an I/O failed
inline constexpr int kExitUsage = 2;    // bad flags or arguments

// A command line made ready for absl::ParseCommandLine.
//
// * Abseil flag names cannot hold '-', so "--max-images=3" is rewritten as
//   "--max_images=3": both spellings work.
// * absl::ParseCommandLine exits with status 1 on an undefined flag or a
//   value that does not parse, and the programs reserve 1 for failed calls.
//   Prepare checks first that every flag before "--" is defined and that
//   its value parses, and answers INVALID_ARGUMENT naming the flag
//   otherwise, so the program can exit with kExitUsage.
class CommandLine {
 public:
  static absl::StatusOr<CommandLine> Prepare(int argc, char** argv);

  int argc() const { return static_cast<int>(args_.size()); }
  // Valid while this object lives and is not modified.
  char** argv();

 private:
  std::vector<std::string> args_;
  std::vector<char*> pointers_;
};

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
// ...) when they are bad.
absl::StatusOr<std::unique_ptr<TerrainMapClient>> ConnectWithFlags(const std::string& address);

// " [--tls_ca FILE] [--tls_cert FILE --tls_key FILE] [--token_file FILE]",
// for the programs' usage lines.
inline constexpr char kClientSecurityUsage[] =
    " [--tls_ca FILE] [--tls_cert FILE --tls_key FILE] [--token_file FILE]";

}  // namespace locus::client

#endif  // LOCUS_CLIENT_COMMAND_LINE_H_
