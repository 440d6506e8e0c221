#include "storage/frame_store.h"

#include <string>

#include "absl/strings/str_cat.h"
#include "core/status_macros.h"
#include "storage/memory_frame_store.h"
#include "storage/rocksdb_frame_store.h"
#ifdef LOCUS_HAVE_POSTGRES
#include "storage/postgres_frame_store.h"
#endif

namespace locus::storage {

absl::StatusOr<std::unique_ptr<FrameStore>> OpenFrameStore(std::string_view spec,
                                                           const FrameStoreOptions& options) {
  LOCUS_RETURN_IF_ERROR(ValidateRetentionPolicy(options.retention));
  if (spec == "memory") return NewMemoryFrameStore(options.retention, options.receive_clock);
  constexpr std::string_view kRocksDbPrefix = "rocksdb:";
  if (spec.starts_with(kRocksDbPrefix)) {
    const std::string dir(spec.substr(kRocksDbPrefix.size()));
    if (dir.empty()) {
      return absl::InvalidArgumentError("--store: rocksdb needs a directory, as in rocksdb:DIR");
    }
    return OpenRocksDbFrameStore(dir, options.retention, options.receive_clock);
  }
  constexpr std::string_view kPostgresPrefix = "postgres:";
  if (spec.starts_with(kPostgresPrefix)) {
    const std::string conninfo(spec.substr(kPostgresPrefix.size()));
    if (conninfo.empty()) {
      return absl::InvalidArgumentError(
          "--store: postgres needs a database, as in postgres:postgresql://HOST/DB");
    }
#ifdef LOCUS_HAVE_POSTGRES
    return OpenPostgresFrameStore(conninfo, options.retention, options.receive_clock);
#else
    return absl::InvalidArgumentError(
        "--store: this build has no PostgreSQL store (configure with libpq: LOCUS_POSTGRES)");
#endif
  }
  return absl::InvalidArgumentError(
      absl::StrCat("--store: expected \"memory\", \"rocksdb:DIR\" or \"postgres:URI\", got \"",
                   absl::string_view(spec.data(), spec.size()), "\""));
}

}  // namespace locus::storage
