#include "server/auth/token_table.h"

#include <openssl/evp.h>

#include <fstream>
#include <sstream>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"

namespace locus::server::auth {
namespace {

constexpr Role kRoles[] = {Role::kIngest, Role::kRead, Role::kAdmin};
constexpr absl::string_view kHashPrefix = "sha256:";

bool IsNameChar(char c) {
  return absl::ascii_isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-';
}

bool IsLowerHex(absl::string_view text) {
  for (char c : text) {
    if (!absl::ascii_isdigit(static_cast<unsigned char>(c)) && !(c >= 'a' && c <= 'f')) {
      return false;
    }
  }
  return true;
}

// The fields after NAME and the hash: roles= and sources=.
absl::Status ParseGrantFields(const std::vector<absl::string_view>& words, TokenGrant* grant) {
  bool have_roles = false, have_sources = false;
  for (std::size_t i = 2; i < words.size(); ++i) {
    const absl::string_view word = words[i];
    if (absl::StartsWith(word, "roles=") && !have_roles) {
      have_roles = true;
      for (absl::string_view role : absl::StrSplit(word.substr(6), ',')) {
        bool known = false;
        for (Role candidate : kRoles) {
          if (role == RoleName(candidate)) {
            grant->roles |= static_cast<uint8_t>(candidate);
            known = true;
          }
        }
        if (!known) {
          return absl::InvalidArgumentError(
              absl::StrCat("roles: unknown role '", role, "' (ingest, read, admin)"));
        }
      }
    } else if (absl::StartsWith(word, "sources=") && !have_sources) {
      have_sources = true;
      const absl::string_view list = word.substr(8);
      if (list == "*") {
        grant->all_sources = true;
        continue;
      }
      for (absl::string_view source : absl::StrSplit(list, ',')) {
        if (source.empty()) return absl::InvalidArgumentError("sources: an empty source id");
        grant->sources.insert(std::string(source));
      }
    } else {
      return absl::InvalidArgumentError(absl::StrCat(
          "unexpected '", word, "' (expected one roles=... and at most one sources=...)"));
    }
  }
  if (!have_roles) return absl::InvalidArgumentError("roles=...: missing");
  if (grant->Has(Role::kIngest) && !have_sources) {
    return absl::InvalidArgumentError(
        "sources=...: required with role ingest (the source ids it may write, or *)");
  }
  if (!grant->Has(Role::kIngest) && have_sources) {
    return absl::InvalidArgumentError("sources=...: only a token with role ingest writes sources");
  }
  return absl::OkStatus();
}

}  // namespace

absl::string_view RoleName(Role role) {
  switch (role) {
    case Role::kIngest:
      return "ingest";
    case Role::kRead:
      return "read";
    case Role::kAdmin:
      return "admin";
  }
  return "?";
}

std::string TokenGrant::RoleNames() const {
  std::vector<absl::string_view> names;
  for (Role role : kRoles) {
    if (Has(role)) names.push_back(RoleName(role));
  }
  return names.empty() ? "no role" : absl::StrJoin(names, ",");
}

absl::Status CheckTokenSyntax(absl::string_view token) {
  if (token.size() < kMinTokenLength || token.size() > kMaxTokenLength) {
    return absl::InvalidArgumentError(absl::StrCat("a token must have ", kMinTokenLength, " to ",
                                                   kMaxTokenLength, " characters, this one has ",
                                                   token.size()));
  }
  for (char c : token) {
    if (c <= ' ' || c > '~') {
      return absl::InvalidArgumentError(
          "a token must be printable ASCII without spaces (it is sent as a header value)");
    }
  }
  return absl::OkStatus();
}

std::string HashToken(absl::string_view token) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  EVP_Digest(token.data(), token.size(), digest, &length, EVP_sha256(), nullptr);
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out(kHashPrefix);
  for (unsigned int i = 0; i < length; ++i) {
    out.push_back(kHex[digest[i] >> 4]);
    out.push_back(kHex[digest[i] & 0xf]);
  }
  return out;
}

absl::StatusOr<TokenTable> TokenTable::Parse(absl::string_view text, absl::string_view file_name) {
  TokenTable table;
  absl::flat_hash_set<std::string> names;
  bool have_magic = false;
  int line_number = 0;
  for (absl::string_view line : absl::StrSplit(text, '\n')) {
    ++line_number;
    const auto bad = [&](absl::string_view why) {
      return absl::InvalidArgumentError(absl::StrCat(file_name, ":", line_number, ": ", why));
    };
    if (const std::size_t hash = line.find('#'); hash != absl::string_view::npos) {
      line = line.substr(0, hash);
    }
    const std::vector<absl::string_view> words =
        absl::StrSplit(line, absl::ByAnyChar(" \t\r"), absl::SkipEmpty());
    if (words.empty()) continue;
    if (!have_magic) {
      if (absl::StrJoin(words, " ") != kTokenFileMagic) {
        return bad(absl::StrCat("expected the header \"", kTokenFileMagic, "\""));
      }
      have_magic = true;
      continue;
    }
    auto grant = std::make_shared<TokenGrant>();
    grant->name = std::string(words[0]);
    bool name_ok = true;
    for (char c : grant->name) name_ok = name_ok && IsNameChar(c);
    if (!name_ok) return bad("the name may hold only A-Z a-z 0-9 _ . -");
    if (!names.insert(grant->name).second) {
      return bad(absl::StrCat("the name '", grant->name, "' is used twice"));
    }
    if (words.size() < 2 || !absl::StartsWith(words[1], kHashPrefix) ||
        words[1].size() != kHashPrefix.size() + 64 ||
        !IsLowerHex(words[1].substr(kHashPrefix.size()))) {
      return bad(
          "expected sha256: and 64 lowercase hex digits after the name (locus-server "
          "--hash_token)");
    }
    if (absl::Status fields = ParseGrantFields(words, grant.get()); !fields.ok()) {
      return bad(fields.message());
    }
    if (!table.by_hash_.emplace(std::string(words[1]), std::move(grant)).second) {
      return bad("this token's hash is on an earlier line too");
    }
  }
  if (!have_magic) {
    return absl::InvalidArgumentError(
        absl::StrCat(file_name, ": empty; expected the header \"", kTokenFileMagic, "\""));
  }
  return table;
}

absl::StatusOr<TokenTable> TokenTable::Load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat(path, ": cannot open"));
  std::stringstream text;
  text << in.rdbuf();
  if (in.bad()) return absl::NotFoundError(absl::StrCat(path, ": cannot read"));
  return Parse(text.str(), path);
}

std::shared_ptr<const TokenGrant> TokenTable::Find(absl::string_view token) const {
  return FindByHash(HashToken(token));
}

std::shared_ptr<const TokenGrant> TokenTable::FindByHash(absl::string_view token_hash) const {
  const auto it = by_hash_.find(token_hash);
  return it == by_hash_.end() ? nullptr : it->second;
}

}  // namespace locus::server::auth
