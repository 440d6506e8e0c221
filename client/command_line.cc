#include "client/command_line.h"

#include <algorithm>

#include "absl/flags/commandlineflag.h"
#include "absl/flags/flag.h"
#include "absl/flags/reflection.h"
#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"

ABSL_FLAG(std::string, tls_ca, "",
          "PEM CA certificate(s) of the server's certificate: connect with TLS (empty: plaintext)");
ABSL_FLAG(std::string, tls_cert, "",
          "PEM client certificate chain, for a server that asks for mutual TLS (with --tls_key)");
ABSL_FLAG(std::string, tls_key, "", "PEM private key of --tls_cert");
ABSL_FLAG(std::string, token_file, "",
          "file holding the bearer token sent with every call (the token itself; the server "
          "keeps only its hash)");

namespace locus::client {
namespace {

// Abseil's usage flags, which absl::ParseCommandLine handles itself.
bool IsUsageFlag(absl::string_view name) {
  return name == "help" || name == "helpfull" || name == "helpshort" || name == "helppackage" ||
         name == "helpon" || name == "helpmatch" || name == "version" || name == "only_check_args";
}

}  // namespace

absl::StatusOr<CommandLine> CommandLine::Prepare(int argc, char** argv) {
  CommandLine out;
  out.args_.assign(argv, argv + argc);
  bool flags_ended = false;
  for (std::size_t i = 1; i < out.args_.size(); ++i) {
    std::string& arg = out.args_[i];
    if (flags_ended) continue;
    if (arg == "--") {
      flags_ended = true;
      continue;
    }
    // A flag starts with '-' or "--" and then a letter; "-1,2" is a value.
    const std::size_t dashes =
        absl::StartsWith(arg, "--") ? 2 : (absl::StartsWith(arg, "-") ? 1 : 0);
    if (dashes == 0 || arg.size() <= dashes ||
        !absl::ascii_isalpha(static_cast<unsigned char>(arg[dashes]))) {
      continue;  // positional
    }
    const std::size_t equals = arg.find('=');
    const std::size_t name_end = equals == std::string::npos ? arg.size() : equals;
    const std::string typed = arg.substr(dashes, name_end - dashes);  // for messages
    std::replace(arg.begin() + dashes, arg.begin() + name_end, '-', '_');
    const std::string name = arg.substr(dashes, name_end - dashes);
    const bool has_value = equals != std::string::npos;

    if (IsUsageFlag(name)) continue;
    absl::CommandLineFlag* flag = absl::FindCommandLineFlag(name);
    if (flag == nullptr) {
      // --nofoo negates a boolean --foo.
      if (absl::StartsWith(name, "no") && !has_value) {
        absl::CommandLineFlag* negated = absl::FindCommandLineFlag(name.substr(2));
        if (negated != nullptr && negated->IsOfType<bool>()) continue;
      }
      return absl::InvalidArgumentError(absl::StrCat("--", typed, ": unknown flag"));
    }
    if (flag->IsOfType<bool>() && !has_value) continue;
    std::string value;
    if (has_value) {
      value = arg.substr(equals + 1);
    } else if (i + 1 < out.args_.size()) {
      value = out.args_[++i];  // "--flag value"
    } else {
      return absl::InvalidArgumentError(absl::StrCat("--", typed, ": missing value"));
    }
    // Parsing sets the flag; absl::ParseCommandLine sets it again.
    std::string error;
    if (!flag->ParseFrom(value, &error)) {
      return absl::InvalidArgumentError(
          absl::StrCat("--", typed, ": bad value \"", value, "\": ", error));
    }
  }
  return out;
}

absl::StatusOr<ClientSecurity> ClientSecurityFromFlags() {
  return LoadClientSecurity(ClientSecurityFiles{
      .tls_ca = absl::GetFlag(FLAGS_tls_ca),
      .tls_cert = absl::GetFlag(FLAGS_tls_cert),
      .tls_key = absl::GetFlag(FLAGS_tls_key),
      .token_file = absl::GetFlag(FLAGS_token_file),
  });
}

absl::StatusOr<std::unique_ptr<TerrainMapClient>> ConnectWithFlags(const std::string& address) {
  absl::StatusOr<ClientSecurity> security = ClientSecurityFromFlags();
  if (!security.ok()) return security.status();
  ClientOptions options;
  options.security = *std::move(security);
  absl::StatusOr<std::unique_ptr<TerrainMapClient>> client =
      TerrainMapClient::Connect(address, std::move(options));
  if (!client.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("--server: ", client.status().message()));
  }
  return client;
}

char** CommandLine::argv() {
  pointers_.clear();
  for (std::string& arg : args_) pointers_.push_back(arg.data());
  pointers_.push_back(nullptr);
  return pointers_.data();
}

}  // namespace locus::client
