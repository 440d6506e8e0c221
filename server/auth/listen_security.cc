#include "server/auth/listen_security.h"

#include <arpa/inet.h>
#include <openssl/bio.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/x509.h>

#include <cstring>
#include <fstream>
#include <sstream>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/strip.h"

namespace locus::server::auth {
namespace {

bool IsLoopbackHost(const std::string& host) {
  if (absl::EqualsIgnoreCase(host, "localhost")) return true;
  in_addr v4{};
  if (inet_pton(AF_INET, host.c_str(), &v4) == 1) {
    return (ntohl(v4.s_addr) >> 24) == 127;
  }
  in6_addr v6{};
  if (inet_pton(AF_INET6, host.c_str(), &v6) == 1) {
    if (IN6_IS_ADDR_LOOPBACK(&v6)) return true;
    return IN6_IS_ADDR_V4MAPPED(&v6) && v6.s6_addr[12] == 127;
  }
  return false;
}

// The bytes of a PEM file named by `flag`.
absl::StatusOr<std::string> ReadFile(absl::string_view flag, const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  if (!in || text.str().empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("--", flag, ": cannot read '", path, "' (or it is empty)"));
  }
  return text.str();
}

struct BioDeleter {
  void operator()(BIO* bio) const { BIO_free(bio); }
};
struct X509Deleter {
  void operator()(X509* cert) const { X509_free(cert); }
};
struct KeyDeleter {
  void operator()(EVP_PKEY* key) const { EVP_PKEY_free(key); }
};

std::unique_ptr<BIO, BioDeleter> MemoryBio(const std::string& pem) {
  return std::unique_ptr<BIO, BioDeleter>(
      BIO_new_mem_buf(pem.data(), static_cast<int>(pem.size())));
}

// The first certificate of a PEM file, or null when it holds none.
std::unique_ptr<X509, X509Deleter> FirstCertificate(const std::string& pem) {
  auto bio = MemoryBio(pem);
  return std::unique_ptr<X509, X509Deleter>(
      PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr));
}

}  // namespace

absl::Status ReadTlsFiles(const TlsOptions& tls, std::string* cert_pem, std::string* key_pem,
                          std::string* client_ca_pem) {
  absl::StatusOr<std::string> cert = ReadFile("tls_cert", tls.cert_file);
  if (!cert.ok()) return cert.status();
  absl::StatusOr<std::string> key = ReadFile("tls_key", tls.key_file);
  if (!key.ok()) return key.status();
  const std::unique_ptr<X509, X509Deleter> certificate = FirstCertificate(*cert);
  if (certificate == nullptr) {
    return absl::InvalidArgumentError(
        absl::StrCat("--tls_cert: '", tls.cert_file, "' holds no PEM certificate"));
  }
  auto key_bio = MemoryBio(*key);
  const std::unique_ptr<EVP_PKEY, KeyDeleter> private_key(
      PEM_read_bio_PrivateKey(key_bio.get(), nullptr, nullptr, nullptr));
  if (private_key == nullptr) {
    return absl::InvalidArgumentError(
        absl::StrCat("--tls_key: '", tls.key_file, "' holds no unencrypted PEM private key"));
  }
  if (X509_check_private_key(certificate.get(), private_key.get()) != 1) {
    return absl::InvalidArgumentError(absl::StrCat("--tls_key: '", tls.key_file,
                                                   "' is not the key of the certificate in '",
                                                   tls.cert_file, "' (--tls_cert)"));
  }
  if (!tls.client_ca_file.empty()) {
    absl::StatusOr<std::string> client_ca = ReadFile("tls_client_ca", tls.client_ca_file);
    if (!client_ca.ok()) return client_ca.status();
    if (FirstCertificate(*client_ca) == nullptr) {
      return absl::InvalidArgumentError(
          absl::StrCat("--tls_client_ca: '", tls.client_ca_file, "' holds no PEM certificate"));
    }
    *client_ca_pem = *std::move(client_ca);
  }
  *cert_pem = *std::move(cert);
  *key_pem = *std::move(key);
  return absl::OkStatus();
}

bool IsLoopbackListenAddress(absl::string_view listen_address) {
  if (absl::StartsWith(listen_address, "unix:") ||
      absl::StartsWith(listen_address, "unix-abstract:")) {
    return true;
  }
  const std::size_t colon = listen_address.rfind(':');
  if (colon == absl::string_view::npos) return false;
  absl::string_view host = listen_address.substr(0, colon);
  if (absl::ConsumePrefix(&host, "[") && !absl::ConsumeSuffix(&host, "]")) return false;
  return IsLoopbackHost(std::string(host));
}

absl::Status CheckListenSecurity(const ServerOptions& options) {
  const TlsOptions& tls = options.tls;
  if (tls.cert_file.empty() != tls.key_file.empty()) {
    return absl::InvalidArgumentError(
        "--tls_cert, --tls_key: give both (the certificate chain and its private key) or neither");
  }
  if (!tls.client_ca_file.empty() && tls.cert_file.empty()) {
    return absl::InvalidArgumentError(
        "--tls_client_ca: mutual TLS needs TLS: give --tls_cert and --tls_key too");
  }
  if (options.listen_address.empty() || IsLoopbackListenAddress(options.listen_address) ||
      options.insecure_listen_anywhere) {
    return absl::OkStatus();
  }
  if (tls.cert_file.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--listen: '", options.listen_address,
        "' is not a loopback address and the port has no TLS: anyone on the network could read "
        "the traffic and write frames. Give --tls_cert and --tls_key (and --token_file or "
        "--tls_client_ca), listen on 127.0.0.1, or start with --insecure_listen_anywhere"));
  }
  if (options.token_file.empty() && tls.client_ca_file.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--listen: '", options.listen_address,
        "' is not a loopback address and no peer is authenticated: anyone on the network could "
        "write frames. Give --token_file or --tls_client_ca, or start with "
        "--insecure_listen_anywhere"));
  }
  return absl::OkStatus();
}

}  // namespace locus::server::auth
