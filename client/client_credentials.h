#ifndef LOCUS_CLIENT_CLIENT_CREDENTIALS_H_
#define LOCUS_CLIENT_CLIENT_CREDENTIALS_H_

// How a Locus client proves who it talks to and who it is: TLS (the server
// verified against a CA; optionally a client certificate for mutual TLS)
// and a bearer token sent with every call.

#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "grpcpp/security/credentials.h"
#include "grpcpp/support/client_interceptor.h"

namespace locus::client {

struct ClientSecurity {
  // PEM CA certificate(s) the server's certificate must chain to, its name
  // matching the address's host. Non-empty: TLS; empty: plaintext.
  std::string tls_ca_pem;
  // The client's PEM certificate chain and private key, for a server that
  // asks for mutual TLS: both or neither, and only with TLS.
  std::string tls_cert_pem;
  std::string tls_key_pem;
  // Sent as "authorization: Bearer TOKEN" with every call (over plaintext
  // too: a loopback server checks tokens as well); empty: none.
  std::string bearer_token;
};

// File names of the above, as the programs' flags give them (empty: not
// used). The token file holds the token itself, surrounding whitespace
// ignored.
struct ClientSecurityFiles {
  std::string tls_ca;      // --tls_ca
  std::string tls_cert;    // --tls_cert
  std::string tls_key;     // --tls_key
  std::string token_file;  // --token_file
};

// INVALID_ARGUMENT naming the field when `security` is inconsistent: half
// a client identity, a client identity without TLS, a token that cannot be
// sent as a header value (printable ASCII, no spaces).
absl::Status CheckClientSecurity(const ClientSecurity& security);

// Reads the files and checks the result. INVALID_ARGUMENT naming the flag
// (--tls_ca, --tls_cert, --tls_key, --token_file) and the file for one that
// cannot be read or is empty, and as CheckClientSecurity.
absl::StatusOr<ClientSecurity> LoadClientSecurity(const ClientSecurityFiles& files);

// SSL credentials for a TLS `security`, insecure ones otherwise.
std::shared_ptr<grpc::ChannelCredentials> MakeChannelCredentials(const ClientSecurity& security);

// The interceptors that add the bearer token to every call (none without
// one), for grpc::experimental::CreateCustomChannelWithInterceptors or an
// in-process channel.
std::vector<std::unique_ptr<grpc::experimental::ClientInterceptorFactoryInterface>>
MakeClientInterceptors(const ClientSecurity& security);

}  // namespace locus::client

#endif  // LOCUS_CLIENT_CLIENT_CREDENTIALS_H_
