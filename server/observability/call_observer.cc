#include "server/observability/call_observer.h"

#include <random>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "grpcpp/server_context.h"
#include "grpcpp/support/interceptor.h"
#include "program/log_rate_limit.h"
#include "program/logging.h"

namespace locus::server::observability {
namespace {

using grpc::experimental::InterceptionHookPoints;
using program::LogLevel;

// Long enough for a message that names a field; the rest is cut.
constexpr std::size_t kMaxLoggedMessage = 300;

bool IsRequestId(absl::string_view id) {
  if (id.empty() || id.size() > 64) return false;
  for (const char c : id) {
    if (!absl::ascii_isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '_' && c != ':' &&
        c != '-') {
      return false;
    }
  }
  return true;
}

class CallObserver final : public grpc::experimental::Interceptor {
 public:
  CallObserver(RpcMetrics* metrics, program::LogRateLimit* refused_log,
               grpc::experimental::ServerRpcInfo* info)
      : metrics_(metrics),
        refused_log_(refused_log),
        info_(info),
        method_(info->method() == nullptr ? "" : info->method()),
        request_id_(RequestIdFor("")),
        start_(absl::Now()) {
    metrics_->Started(method_);
  }
  // gRPC is done with the call; one that sent no status was cancelled.
  ~CallObserver() override {
    if (!finished_) Finish(grpc::Status(grpc::StatusCode::CANCELLED, "no status sent"));
  }

  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::POST_RECV_INITIAL_METADATA)) {
      const auto found = methods->GetRecvInitialMetadata()->find(kRequestIdKey);
      if (found != methods->GetRecvInitialMetadata()->end()) {
        request_id_ = RequestIdFor(absl::string_view(found->second.data(), found->second.size()));
      }
    }
    if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::PRE_SEND_INITIAL_METADATA)) {
      methods->GetSendInitialMetadata()->emplace(kRequestIdKey, request_id_);
      id_sent_ = true;
    }
    if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::PRE_SEND_STATUS) &&
        !finished_) {
      // A call that fails before any reply sends its status alone: the id
      // goes with it.
      if (!id_sent_) methods->GetSendTrailingMetadata()->emplace(kRequestIdKey, request_id_);
      Finish(methods->GetSendStatus());
    }
    methods->Proceed();
  }

 private:
  void Finish(const grpc::Status& status) {
    finished_ = true;
    const double seconds = absl::ToDoubleSeconds(absl::Now() - start_);
    const std::string code =
        absl::StatusCodeToString(static_cast<absl::StatusCode>(status.error_code()));
    metrics_->Finished(method_, code, seconds);
    const LogLevel level = absl::StartsWith(method_, "/grpc.health.v1.") ? LogLevel::kDebug
                           : status.ok()                                 ? LogLevel::kInfo
                                                                         : LogLevel::kWarning;
    if (!program::LogEnabled(level)) return;
    // A client can send refused calls at will: their lines are rate limited
    // like auth's call_refused (program::LogRateLimit).
    if (status.error_code() == grpc::StatusCode::UNAUTHENTICATED ||
        status.error_code() == grpc::StatusCode::PERMISSION_DENIED) {
      const program::LogRateLimit::Admission admitted = refused_log_->Admit(code, absl::Now());
      if (admitted.suppressed > 0) {
        program::Log(level, "rpc_suppressed",
                     {{"message", absl::StrCat("suppressed ", admitted.suppressed, " rpc lines of ",
                                               code, " calls")},
                      {"code", code},
                      {"suppressed", admitted.suppressed}});
      }
      if (!admitted.log) return;
    }
    const std::string peer = info_->server_context()->peer();
    if (status.ok()) {
      program::Log(level, "rpc",
                   {{"request_id", request_id_},
                    {"method", method_},
                    {"code", code},
                    {"ms", seconds * 1e3},
                    {"peer", peer}});
    } else {
      program::Log(level, "rpc",
                   {{"request_id", request_id_},
                    {"method", method_},
                    {"code", code},
                    {"ms", seconds * 1e3},
                    {"peer", peer},
                    {"message", status.error_message().substr(0, kMaxLoggedMessage)}});
    }
  }

  RpcMetrics* const metrics_;
  program::LogRateLimit* const refused_log_;
  grpc::experimental::ServerRpcInfo* const info_;
  const std::string method_;
  std::string request_id_;
  const absl::Time start_;
  bool id_sent_ = false;
  bool finished_ = false;
};

class CallObserverFactory final : public grpc::experimental::ServerInterceptorFactoryInterface {
 public:
  explicit CallObserverFactory(RpcMetrics* metrics) : metrics_(metrics) {}
  grpc::experimental::Interceptor* CreateServerInterceptor(
      grpc::experimental::ServerRpcInfo* info) override {
    return new CallObserver(metrics_, &refused_log_, info);
  }

 private:
  RpcMetrics* const metrics_;
  // Per server: its refused calls' rpc lines, 10 a second per code.
  program::LogRateLimit refused_log_{10};
};

}  // namespace

std::string RequestIdFor(absl::string_view from_client) {
  if (IsRequestId(from_client)) return std::string(from_client);
  thread_local std::mt19937_64 random{std::random_device{}()};
  return absl::StrFormat("%016x", random());
}

std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface> NewCallObserverFactory(
    RpcMetrics* metrics) {
  return std::make_unique<CallObserverFactory>(metrics);
}

}  // namespace locus::server::observability
