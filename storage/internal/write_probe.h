#ifndef LOCUS_STORAGE_INTERNAL_WRITE_PROBE_H_
#define LOCUS_STORAGE_INTERNAL_WRITE_PROBE_H_

// Whether a directory takes writes again after a failed one: the store
// reopens its database only once this says so, so that a store whose disk
// is still failing keeps its open database (and its reads) instead of
// trading it for one that cannot open.

#include <cstddef>
#include <string>

#include "absl/status/status.h"

namespace locus::storage::internal {

// Bytes the probe writes and syncs: more than a file-size limit or a
// nearly full disk that still fails the store's writes would let through.
inline constexpr std::size_t kWriteProbeBytes = std::size_t{1} << 20;

// Writes kWriteProbeBytes to a scratch file in `dir`, syncs and removes it.
// OK when every step succeeds; UNAVAILABLE naming the file and the errno
// text otherwise (RESOURCE_EXHAUSTED for ENOSPC).
absl::Status ProbeWritable(const std::string& dir);

}  // namespace locus::storage::internal

#endif  // LOCUS_STORAGE_INTERNAL_WRITE_PROBE_H_
