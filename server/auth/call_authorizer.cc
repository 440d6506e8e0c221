#include "server/auth/call_authorizer.h"

#include <algorithm>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/time/clock.h"
#include "program/logging.h"
#include "server/auth/method_policy.h"

namespace locus::server::auth {
namespace {

// A client's source id as it may appear in a message: escaped, and cut
// short (it is not yet validated when access is checked).
std::string QuotedSource(absl::string_view source_id) {
  constexpr std::size_t kMaxShown = 64;
  std::string shown = absl::CHexEscape(source_id.substr(0, kMaxShown));
  if (source_id.size() > kMaxShown) absl::StrAppend(&shown, "...");
  return absl::StrCat("'", shown, "'");
}

std::string SourceList(const TokenGrant& grant) {
  if (grant.sources.empty()) return "none";
  std::vector<std::string> sources(grant.sources.begin(), grant.sources.end());
  std::sort(sources.begin(), sources.end());
  return absl::StrJoin(sources, ", ");
}

// The token of "Bearer TOKEN" (the scheme is case-insensitive); empty when
// `value` is not one.
absl::string_view BearerToken(absl::string_view value) {
  constexpr absl::string_view kScheme = "bearer ";
  if (value.size() <= kScheme.size() ||
      !absl::EqualsIgnoreCase(value.substr(0, kScheme.size()), kScheme)) {
    return {};
  }
  return absl::StripAsciiWhitespace(value.substr(kScheme.size()));
}

}  // namespace

absl::Status CallAccess::CheckSource(absl::string_view field, absl::string_view source_id) const {
  if (authorizer_ == nullptr) return absl::OkStatus();
  return authorizer_->CheckSource(token_hash_, field, source_id);
}

absl::StatusOr<std::unique_ptr<CallAuthorizer>> CallAuthorizer::Create(std::string token_file) {
  absl::StatusOr<TokenTable> tokens = TokenTable::Load(token_file);
  if (!tokens.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("--token_file: ", tokens.status().message()));
  }
  return std::unique_ptr<CallAuthorizer>(new CallAuthorizer(
      std::move(token_file), std::make_shared<const TokenTable>(*std::move(tokens))));
}

absl::StatusOr<std::size_t> CallAuthorizer::Reload() {
  absl::StatusOr<TokenTable> tokens = TokenTable::Load(token_file_);
  if (!tokens.ok()) return tokens.status();
  auto table = std::make_shared<const TokenTable>(*std::move(tokens));
  const std::size_t size = table->size();
  absl::MutexLock lock(&tokens_mutex_);
  tokens_ = std::move(table);
  return size;
}

std::shared_ptr<const TokenTable> CallAuthorizer::tokens() const {
  absl::MutexLock lock(&tokens_mutex_);
  return tokens_;
}

CallAccess CallAuthorizer::Authorize(absl::string_view full_method,
                                     const std::vector<absl::string_view>& authorization) const {
  CallAccess access;
  access.authorizer_ = this;
  const MethodPolicy policy = PolicyOf(full_method);
  if (policy.open) return access;
  const absl::string_view method = ShortMethodName(full_method);
  const absl::string_view token = authorization.size() == 1 ? BearerToken(authorization[0]) : "";
  if (token.empty()) {
    access.status_ = absl::UnauthenticatedError(absl::StrCat(
        method, ": ",
        authorization.empty() ? "no bearer token"
                              : "the authorization metadata is not one "
                                "'Bearer TOKEN'",
        "; send 'authorization: Bearer TOKEN' (the Locus programs: --token_file FILE)"));
    return access;
  }
  access.token_hash_ = HashToken(token);
  const std::shared_ptr<const TokenGrant> grant = tokens()->FindByHash(access.token_hash_);
  if (grant == nullptr) {
    access.status_ = absl::UnauthenticatedError(
        absl::StrCat(method, ": the bearer token is not one this server accepts"));
  } else if (!policy.role.has_value()) {
    access.status_ = absl::PermissionDeniedError(absl::StrCat(method, ": no token may call it"));
  } else if (!grant->Has(*policy.role)) {
    access.status_ = absl::PermissionDeniedError(
        absl::StrCat(method, ": needs role ", RoleName(*policy.role), "; token '", grant->name,
                     "' has ", grant->RoleNames()));
  }
  return access;
}

absl::Status CallAuthorizer::CheckSource(absl::string_view token_hash, absl::string_view field,
                                         absl::string_view source_id) const {
  const std::shared_ptr<const TokenGrant> grant = tokens()->FindByHash(token_hash);
  if (grant == nullptr) {
    return absl::UnauthenticatedError(absl::StrCat(
        field, ": the call's bearer token is no longer one this server accepts; not stored"));
  }
  if (!grant->Has(Role::kIngest)) {
    return absl::PermissionDeniedError(
        absl::StrCat(field, ": token '", grant->name, "' has no role ingest; not stored"));
  }
  if (!grant->MayWrite(source_id)) {
    return absl::PermissionDeniedError(absl::StrCat(
        field, ": token '", grant->name, "' may not write source ", QuotedSource(source_id),
        " (it may write: ", SourceList(*grant), "); not stored"));
  }
  return absl::OkStatus();
}

void CallAuthorizer::Decide(const grpc::ServerContextBase* call, absl::string_view full_method,
                            absl::string_view peer,
                            const std::vector<absl::string_view>& authorization) {
  CallAccess access = Authorize(full_method, authorization);
  if (!access.status().ok()) {
    const std::string code = absl::StatusCodeToString(access.status().code());
    const program::LogRateLimit::Admission admitted = refusal_log_.Admit(code, absl::Now());
    if (admitted.suppressed > 0) {
      program::Log(program::LogLevel::kWarning, "call_refused_suppressed",
                   {{"message", absl::StrCat("suppressed ", admitted.suppressed,
                                             " call_refused lines (more than ",
                                             kRefusalLinesPerSecond, " a second)")},
                    {"code", code},
                    {"suppressed", admitted.suppressed}});
    }
    if (admitted.log) {
      // The reason names the token's name at most, never the token.
      program::Log(program::LogLevel::kWarning, "call_refused",
                   {{"message", absl::StrCat("refused a call from ", peer)},
                    {"method", full_method},
                    {"code", code},
                    {"reason", access.status().message()}});
    }
  }
  absl::MutexLock lock(&calls_mutex_);
  calls_.insert_or_assign(call, std::move(access));
}

void CallAuthorizer::Forget(const grpc::ServerContextBase* call) {
  absl::MutexLock lock(&calls_mutex_);
  calls_.erase(call);
}

CallAccess CallAuthorizer::AccessOf(const grpc::ServerContextBase* call) const {
  absl::MutexLock lock(&calls_mutex_);
  const auto it = calls_.find(call);
  if (it != calls_.end()) return it->second;
  CallAccess refused;
  refused.authorizer_ = this;
  refused.status_ = absl::PermissionDeniedError("the call's access was never decided");
  return refused;
}

}  // namespace locus::server::auth
