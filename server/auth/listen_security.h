#ifndef LOCUS_SERVER_AUTH_LISTEN_SECURITY_H_
#define LOCUS_SERVER_AUTH_LISTEN_SECURITY_H_

// Transport security of locus-server's listening port: TLS from PEM files,
// and the rule that only loopback may be served without it.

#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "server/server_options.h"

namespace locus::server::auth {

// True when only this machine can reach `listen_address`: 127.0.0.0/8,
// ::1 (or ::ffff:127.x.y.z), "localhost", and unix: / unix-abstract:
// sockets. Everything else is not, including 0.0.0.0, [::], an empty host
// and any other host name.
bool IsLoopbackListenAddress(absl::string_view listen_address);

// The rule of --listen beyond loopback: the port needs TLS (--tls_cert,
// --tls_key) and a way to tell its peers apart (--token_file or
// --tls_client_ca), unless `options.insecure_listen_anywhere`.
// INVALID_ARGUMENT naming the flags otherwise; also for half a TLS
// configuration (a certificate without its key, a client CA without a
// certificate).
absl::Status CheckListenSecurity(const ServerOptions& options);

// Reads and checks the PEM files of `tls` (cert_file and key_file set):
// the certificate chain, its private key and, with client_ca_file, the
// client CA. INVALID_ARGUMENT naming the flag for a file that cannot be
// read, is not PEM of the right kind, or a key that does not belong to the
// certificate.
absl::Status ReadTlsFiles(const TlsOptions& tls, std::string* cert_pem, std::string* key_pem,
                          std::string* client_ca_pem);

}  // namespace locus::server::auth

#endif  // LOCUS_SERVER_AUTH_LISTEN_SECURITY_H_
