#ifndef LOCUS_SERVER_AUTH_CALL_AUTHORIZER_H_
#define LOCUS_SERVER_AUTH_CALL_AUTHORIZER_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/container/flat_hash_map.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/synchronization/mutex.h"
#include "program/log_rate_limit.h"
#include "server/auth/token_table.h"

namespace grpc {
class ServerContextBase;
}

namespace locus::server::auth {

class CallAuthorizer;

// What one call may do, decided from its bearer token as it starts. The
// default value allows everything (a server without --token_file).
class CallAccess {
 public:
  CallAccess() = default;

  // OK when the call's method is allowed; UNAUTHENTICATED for a missing or
  // unknown token, PERMISSION_DENIED for a token without the method's role.
  const absl::Status& status() const { return status_; }
  // OK when the call may write `source_id`; PERMISSION_DENIED naming `field`
  // and the source otherwise. Asks the token table of the moment, so a
  // token that a reload removed or narrowed is refused from its next frame
  // on (UNAUTHENTICATED once removed).
  absl::Status CheckSource(absl::string_view field, absl::string_view source_id) const;

 private:
  friend class CallAuthorizer;
  absl::Status status_;
  const CallAuthorizer* authorizer_ = nullptr;  // null: every source
  std::string token_hash_;                      // HashToken of the call's token
};

// The bearer-token check of every call (server/README.md, "Who may do
// what"). The AuthInterceptor decides each call as it starts (Decide) and
// forgets it when gRPC is done with it; handlers ask AccessOf for the
// decision and refuse with its status, because a gRPC server interceptor
// cannot end a call with a status of its own. Tokens are never logged or
// put in messages; a refusal is logged with the method, the peer and the
// token's name, at most kRefusalLinesPerSecond lines a second per status
// code (a client can send refused calls at will; the log must not fill the
// disk): the rest are counted, and the next line logged is preceded by one
// call_refused_suppressed line with their number. Thread-safe.
class CallAuthorizer {
 public:
  static constexpr int kRefusalLinesPerSecond = 10;

  // The tokens of `token_file`; INVALID_ARGUMENT starting "--token_file: "
  // when it cannot be read or does not parse.
  static absl::StatusOr<std::unique_ptr<CallAuthorizer>> Create(std::string token_file);

  // Reads the token file again: its tokens apply to every call and frame
  // from now on, and the number of them is returned. A file that cannot be
  // read or does not parse leaves the tokens as they were and the status
  // says why (INVALID_ARGUMENT naming the file and line).
  absl::StatusOr<std::size_t> Reload();

  // The decision for a call of `full_method` ("/locus.v1.TerrainMapService/
  // GetStats") that sent these `authorization` metadata values.
  CallAccess Authorize(absl::string_view full_method,
                       const std::vector<absl::string_view>& authorization) const;

  // Records Authorize's decision for `call`, logging a refusal with `peer`.
  void Decide(const grpc::ServerContextBase* call, absl::string_view full_method,
              absl::string_view peer, const std::vector<absl::string_view>& authorization);
  void Forget(const grpc::ServerContextBase* call);
  // The decision recorded for `call`; PERMISSION_DENIED when none was (the
  // check fails closed).
  CallAccess AccessOf(const grpc::ServerContextBase* call) const;

  const std::string& token_file() const { return token_file_; }

 private:
  friend class CallAccess;
  CallAuthorizer(std::string token_file, std::shared_ptr<const TokenTable> tokens)
      : token_file_(std::move(token_file)), tokens_(std::move(tokens)) {}

  std::shared_ptr<const TokenTable> tokens() const;
  absl::Status CheckSource(absl::string_view token_hash, absl::string_view field,
                           absl::string_view source_id) const;

  const std::string token_file_;
  mutable absl::Mutex tokens_mutex_;
  std::shared_ptr<const TokenTable> tokens_ ABSL_GUARDED_BY(tokens_mutex_);
  mutable absl::Mutex calls_mutex_;
  absl::flat_hash_map<const grpc::ServerContextBase*, CallAccess> calls_
      ABSL_GUARDED_BY(calls_mutex_);
  program::LogRateLimit refusal_log_{kRefusalLinesPerSecond};
};

}  // namespace locus::server::auth

#endif  // LOCUS_SERVER_AUTH_CALL_AUTHORIZER_H_
