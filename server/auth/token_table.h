#ifndef LOCUS_SERVER_AUTH_TOKEN_TABLE_H_
#define LOCUS_SERVER_AUTH_TOKEN_TABLE_H_

// The bearer tokens a locus-server accepts (--token_file), each with its
// roles and, for ingest, the source ids it may write. Only SHA-256 digests
// of the tokens are held, in the file and in memory.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/container/flat_hash_set.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace locus::server::auth {

// What a token may do; a token holds any combination.
enum class Role : uint8_t {
  kIngest = 1 << 0,  // StreamFrames, ReportFootContacts: only its sources
  kRead = 1 << 1,    // maps, subimages, watches, stats, compensation and calibration reads
  kAdmin = 1 << 2,   // SetCalibration, ConfigureCompensation
};

// "ingest", "read", "admin".
absl::string_view RoleName(Role role);

// One line of the token file.
struct TokenGrant {
  std::string name;                          // for messages and logs; never the token
  uint8_t roles = 0;                         // Role bits
  bool all_sources = false;                  // sources=*
  absl::flat_hash_set<std::string> sources;  // when not all_sources

  bool Has(Role role) const { return (roles & static_cast<uint8_t>(role)) != 0; }
  // "ingest,read".
  std::string RoleNames() const;
  bool MayWrite(absl::string_view source_id) const {
    return all_sources || sources.contains(source_id);
  }
};

// Token file, version 1 (text; '#' starts a comment, blank lines are
// ignored, fields are separated by spaces):
//   LOCUS-TOKENS 1
//   NAME sha256:HEX roles=ROLE[,ROLE...] [sources=ID[,ID...]|sources=*]
// NAME is a label for logs ([A-Za-z0-9_.-], unique); HEX the 64 lowercase
// hex digits of SHA-256 over the token's bytes (HashToken; unique); ROLE
// ingest, read or admin. A token with ingest must say which sources it may
// write (sources=* for any); sources= is refused without ingest.
inline constexpr char kTokenFileMagic[] = "LOCUS-TOKENS 1";

// A token is 16 to 4096 printable ASCII characters without spaces (it
// travels as an HTTP/2 header value).
inline constexpr std::size_t kMinTokenLength = 16;
inline constexpr std::size_t kMaxTokenLength = 4096;
// INVALID_ARGUMENT saying what is wrong with `token` (never quoting it).
absl::Status CheckTokenSyntax(absl::string_view token);

// "sha256:" and the lowercase hex SHA-256 digest of `token`'s bytes: what
// a token file line holds (`printf %s TOKEN | sha256sum` gives the hex).
std::string HashToken(absl::string_view token);

class TokenTable {
 public:
  // Parses a token file's text. INVALID_ARGUMENT naming `file_name` and the
  // line for a malformed one.
  static absl::StatusOr<TokenTable> Parse(absl::string_view text, absl::string_view file_name);
  // Reads and parses the file at `path`; NOT_FOUND when it cannot be read.
  static absl::StatusOr<TokenTable> Load(const std::string& path);

  // The grant of `token`, or null when it is not one of the table's.
  std::shared_ptr<const TokenGrant> Find(absl::string_view token) const;
  // The grant of a token by its digest (HashToken), or null.
  std::shared_ptr<const TokenGrant> FindByHash(absl::string_view token_hash) const;
  std::size_t size() const { return by_hash_.size(); }

 private:
  absl::flat_hash_map<std::string, std::shared_ptr<const TokenGrant>> by_hash_;
};

}  // namespace locus::server::auth

#endif  // LOCUS_SERVER_AUTH_TOKEN_TABLE_H_
