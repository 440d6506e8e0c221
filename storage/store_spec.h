#pragma once

#include <string>
#include <string_view>

#include "absl/status/statusor.h"

namespace locus::storage {

// What a --store value names; the frame store and the source-state store
// are opened from the same value.
struct StoreSpec {
  enum class Kind { kMemory, kRocksDb, kPostgres };
  Kind kind = Kind::kMemory;
  // kRocksDb: the directory; kPostgres: the libpq connection string.
  std::string location;
};

// Parses "memory", "rocksdb:DIR" or "postgres:URI". INVALID_ARGUMENT naming
// `--store` for anything else, an empty DIR or URI, or "postgres:" in a build
// without the PostgreSQL store.
absl::StatusOr<StoreSpec> ParseStoreSpec(std::string_view spec);

// What messages call the store of a --store value: "rocksdb:DIR", "memory",
// or the database as "postgres://user@host:port/db", never its password.
// A value ParseStoreSpec refuses is named as it is.
std::string StoreDisplayName(std::string_view spec);

}  // namespace locus::storage
