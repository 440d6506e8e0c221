#ifndef LOCUS_STORAGE_ROCKSDB_FRAME_STORE_H_
#define LOCUS_STORAGE_ROCKSDB_FRAME_STORE_H_

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "storage/frame_store.h"
#include "storage/retention_policy.h"

namespace locus::storage {

// Opens (creating it and its parents when absent) the embedded RocksDB
// store in directory `dir`, loads its index of frames, and reclaims what lies
// outside `retention`. Puts are synced to disk before they return. Frames
// live in time buckets (one column family each, by acquisition time), so
// reclaiming drops whole buckets and frees their files at once (see
// storage/README.md). A write-ahead log that ends inside its last write (a
// crash mid-write: never acknowledged) is replayed without it, with a
// warning on stderr. One process at a time: UNAVAILABLE when the directory
// is locked by another open store; DATA_LOSS when a write-ahead log is
// damaged anywhere else, or the database or its index is corrupt (the
// message names the damage and the `locus-store` commands that salvage the
// store: store_salvage.h); FAILED_PRECONDITION for a store of another
// format; UNAVAILABLE/INTERNAL for other I/O failures. Each message names
// the directory.
// `clock` stamps the receive times retention ages frames by (empty:
// absl::Now()).
absl::StatusOr<std::unique_ptr<FrameStore>> OpenRocksDbFrameStore(
    const std::string& dir, const RetentionPolicy& retention = {}, ReceiveClock clock = {});

}  // namespace locus::storage

#endif  // LOCUS_STORAGE_ROCKSDB_FRAME_STORE_H_
