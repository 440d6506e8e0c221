#include "storage/frame_store.h"

#include <string>

#include "absl/strings/str_cat.h"
#include "core/status_macros.h"
#include "storage/memory_frame_store.h"
#include "storage/rocksdb_frame_store.h"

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
  return absl::InvalidArgumentError(
      absl::StrCat("--store: expected \"memory\" or \"rocksdb:DIR\", got \"",
                   absl::string_view(spec.data(), spec.size()), "\""));
}

}  // namespace locus::storage
