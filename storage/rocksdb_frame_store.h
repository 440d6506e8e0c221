#ifndef LOCUS_STORAGE_ROCKSDB_FRAME_STORE_H_
#define LOCUS_STORAGE_ROCKSDB_FRAME_STORE_H_

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "storage/frame_store.h"

namespace locus::storage {

// Opens (creating it and its parents when absent) the embedded RocksDB
// store in directory `dir`, and loads its index of frames. Puts are synced
// to disk before they return. One process at a time: UNAVAILABLE when the
// directory is locked by another open store, DATA_LOSS when the database or
// its index is corrupt, UNAVAILABLE/INTERNAL for other I/O failures; each
// message names the directory.
absl::StatusOr<std::unique_ptr<FrameStore>> OpenRocksDbFrameStore(const std::string& dir);

}  // namespace locus::storage

#endif  // LOCUS_STORAGE_ROCKSDB_FRAME_STORE_H_
