#include "server/auth/auth_interceptor.h"

#include <string>
#include <vector>

#include "grpcpp/server_context.h"
#include "grpcpp/support/interceptor.h"
#include "server/auth/method_policy.h"

namespace locus::server::auth {
namespace {

using grpc::experimental::InterceptionHookPoints;

class AuthInterceptor final : public grpc::experimental::Interceptor {
 public:
  AuthInterceptor(CallAuthorizer* authorizer, grpc::experimental::ServerRpcInfo* info)
      : authorizer_(authorizer), info_(info) {}
  // The call's context is being destroyed: gRPC is done with it.
  ~AuthInterceptor() override { authorizer_->Forget(info_->server_context()); }

  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::POST_RECV_INITIAL_METADATA)) {
      std::vector<absl::string_view> authorization;
      const auto [begin, end] = methods->GetRecvInitialMetadata()->equal_range("authorization");
      for (auto it = begin; it != end; ++it) {
        authorization.emplace_back(it->second.data(), it->second.size());
      }
      grpc::ServerContextBase* context = info_->server_context();
      authorizer_->Decide(context, info_->method(), context->peer(), authorization);
    }
    methods->Proceed();
  }

 private:
  CallAuthorizer* const authorizer_;
  grpc::experimental::ServerRpcInfo* const info_;
};

class AuthInterceptorFactory final : public grpc::experimental::ServerInterceptorFactoryInterface {
 public:
  explicit AuthInterceptorFactory(CallAuthorizer* authorizer) : authorizer_(authorizer) {}

  grpc::experimental::Interceptor* CreateServerInterceptor(
      grpc::experimental::ServerRpcInfo* info) override {
    if (PolicyOf(info->method()).open) return nullptr;
    return new AuthInterceptor(authorizer_, info);
  }

 private:
  CallAuthorizer* const authorizer_;
};

}  // namespace

std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface> NewAuthInterceptorFactory(
    CallAuthorizer* authorizer) {
  return std::make_unique<AuthInterceptorFactory>(authorizer);
}

}  // namespace locus::server::auth
