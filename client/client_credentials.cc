#include "client/client_credentials.h"

#include <fstream>
#include <sstream>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "grpcpp/support/interceptor.h"

namespace locus::client {
namespace {

using grpc::experimental::InterceptionHookPoints;

class BearerTokenInterceptor final : public grpc::experimental::Interceptor {
 public:
  explicit BearerTokenInterceptor(std::string header_value)
      : header_value_(std::move(header_value)) {}

  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::PRE_SEND_INITIAL_METADATA)) {
      methods->GetSendInitialMetadata()->emplace("authorization", header_value_);
    }
    methods->Proceed();
  }

 private:
  const std::string header_value_;
};

class BearerTokenInterceptorFactory final
    : public grpc::experimental::ClientInterceptorFactoryInterface {
 public:
  explicit BearerTokenInterceptorFactory(const std::string& token)
      : header_value_(absl::StrCat("Bearer ", token)) {}

  grpc::experimental::Interceptor* CreateClientInterceptor(
      grpc::experimental::ClientRpcInfo* /*info*/) override {
    return new BearerTokenInterceptor(header_value_);
  }

 private:
  const std::string header_value_;
};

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

}  // namespace

absl::Status CheckClientSecurity(const ClientSecurity& security) {
  if (security.tls_cert_pem.empty() != security.tls_key_pem.empty()) {
    return absl::InvalidArgumentError(
        "--tls_cert, --tls_key: give both (the client certificate and its key) or neither");
  }
  if (!security.tls_cert_pem.empty() && security.tls_ca_pem.empty()) {
    return absl::InvalidArgumentError(
        "--tls_cert: a client certificate is for TLS: give --tls_ca (the server's CA) too");
  }
  for (char c : security.bearer_token) {
    if (c <= ' ' || c > '~') {
      return absl::InvalidArgumentError(
          "--token_file: the token must be printable ASCII without spaces (it is sent as a "
          "header value)");
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<ClientSecurity> LoadClientSecurity(const ClientSecurityFiles& files) {
  ClientSecurity security;
  // Each file named is read whole into `out`.
  const auto read = [](absl::string_view flag, const std::string& path, std::string* out) {
    if (path.empty()) return absl::OkStatus();
    absl::StatusOr<std::string> text = ReadFile(flag, path);
    if (!text.ok()) return text.status();
    *out = *std::move(text);
    return absl::OkStatus();
  };
  for (const absl::Status& status :
       {read("tls_ca", files.tls_ca, &security.tls_ca_pem),
        read("tls_cert", files.tls_cert, &security.tls_cert_pem),
        read("tls_key", files.tls_key, &security.tls_key_pem),
        read("token_file", files.token_file, &security.bearer_token)}) {
    if (!status.ok()) return status;
  }
  if (!files.token_file.empty()) {
    security.bearer_token = std::string(absl::StripAsciiWhitespace(security.bearer_token));
    if (security.bearer_token.empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat("--token_file: '", files.token_file, "' holds no token"));
    }
  }
  if (absl::Status checked = CheckClientSecurity(security); !checked.ok()) return checked;
  return security;
}

std::shared_ptr<grpc::ChannelCredentials> MakeChannelCredentials(const ClientSecurity& security) {
  if (security.tls_ca_pem.empty()) return grpc::InsecureChannelCredentials();
  grpc::SslCredentialsOptions ssl;
  ssl.pem_root_certs = security.tls_ca_pem;
  ssl.pem_cert_chain = security.tls_cert_pem;
  ssl.pem_private_key = security.tls_key_pem;
  return grpc::SslCredentials(ssl);
}

std::vector<std::unique_ptr<grpc::experimental::ClientInterceptorFactoryInterface>>
MakeClientInterceptors(const ClientSecurity& security) {
  std::vector<std::unique_ptr<grpc::experimental::ClientInterceptorFactoryInterface>> factories;
  if (!security.bearer_token.empty()) {
    factories.push_back(std::make_unique<BearerTokenInterceptorFactory>(security.bearer_token));
  }
  return factories;
}

}  // namespace locus::client
