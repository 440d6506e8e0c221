#include "storage/store_spec.h"

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#ifdef LOCUS_HAVE_POSTGRES
#include "storage/internal/pg_connection.h"
#endif

namespace locus::storage {

absl::StatusOr<StoreSpec> ParseStoreSpec(std::string_view spec) {
  if (spec == "memory") return StoreSpec{};
  constexpr std::string_view kRocksDbPrefix = "rocksdb:";
  if (spec.starts_with(kRocksDbPrefix)) {
    StoreSpec parsed{StoreSpec::Kind::kRocksDb, std::string(spec.substr(kRocksDbPrefix.size()))};
    if (parsed.location.empty()) {
      return absl::InvalidArgumentError("--store: rocksdb needs a directory, as in rocksdb:DIR");
    }
    return parsed;
  }
  constexpr std::string_view kPostgresPrefix = "postgres:";
  if (spec.starts_with(kPostgresPrefix)) {
    StoreSpec parsed{StoreSpec::Kind::kPostgres, std::string(spec.substr(kPostgresPrefix.size()))};
    if (parsed.location.empty()) {
      return absl::InvalidArgumentError(
          "--store: postgres needs a database, as in postgres:postgresql://HOST/DB");
    }
#ifndef LOCUS_HAVE_POSTGRES
    return absl::InvalidArgumentError(
        "--store: this build has no PostgreSQL store (configure with libpq: LOCUS_POSTGRES)");
#endif
    return parsed;
  }
  return absl::InvalidArgumentError(
      absl::StrCat("--store: expected \"memory\", \"rocksdb:DIR\" or \"postgres:URI\", got \"",
                   absl::string_view(spec.data(), spec.size()), "\""));
}

std::string StoreDisplayName(std::string_view spec) {
  const absl::StatusOr<StoreSpec> parsed = ParseStoreSpec(spec);
#ifdef LOCUS_HAVE_POSTGRES
  if (parsed.ok() && parsed->kind == StoreSpec::Kind::kPostgres) {
    return internal::PgDisplayName(parsed->location);
  }
#endif
  return std::string(spec);
}

}  // namespace locus::storage
