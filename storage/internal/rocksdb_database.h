#ifndef LOCUS_STORAGE_INTERNAL_ROCKSDB_DATABASE_H_
#define LOCUS_STORAGE_INTERNAL_ROCKSDB_DATABASE_H_

// The RocksDB database under a frame store: its options, its time-bucket
// column families, and opening it with every bucket's index loaded
// (storage/README.md, "RocksDB layout"). Opened once when the store opens,
// and again when the store reopens after a write failure RocksDB cannot
// resume from.

#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "rocksdb/db.h"
#include "rocksdb/options.h"
#include "storage/frame_info.h"
#include "storage/internal/frame_index.h"

namespace locus::storage::internal {

// One time bucket: a column family holding the frames acquired from its
// start up to the next bucket's start.
struct Bucket {
  rocksdb::ColumnFamilyHandle* handle = nullptr;
  uint64_t frames = 0;
  uint64_t bytes = 0;
  int64_t newest_ns = std::numeric_limits<int64_t>::min();           // acquisition
  int64_t newest_received_ns = std::numeric_limits<int64_t>::min();  // the server's clock
};

// A RocksDB status as an absl::Status with the same meaning, prefixed by
// `context`: NOT_FOUND, DATA_LOSS (corruption), INVALID_ARGUMENT,
// RESOURCE_EXHAUSTED (no space), UNAVAILABLE (I/O), INTERNAL otherwise.
absl::Status FromRocksDb(const rocksdb::Status& status, std::string_view context);

// RocksDB's info log for every database of the server: warnings and errors
// as the program's log events "rocksdb" (program::Log, level mapped, the
// text in "message"), so that --log_format=json keeps stderr JSON lines.
// RocksDB's default is a
// file in the database's directory, and when that directory stops taking
// writes the packaged RocksDB 7.8 aborts the process (an assertion in
// WritableFileWriter) on the second message it logs to a file whose write
// failed; a failed write always makes it log, and closing logs too.
std::shared_ptr<rocksdb::Logger> StderrRocksDbLogger();

// "bucket-" and the bucket's start time as 16 hex digits that sort as
// times do.
std::string BucketName(int64_t start_ns);

// The options of every bucket column family.
rocksdb::ColumnFamilyOptions BucketOptions();

// An open database, its buckets by start time and the index of every frame
// they hold.
struct StoreDatabase {
  std::unique_ptr<rocksdb::DB> db;
  rocksdb::ColumnFamilyHandle* default_handle = nullptr;
  std::map<int64_t, Bucket> buckets;
  FrameIndex index;

  // Releases the handles and closes the database (every Put was synced).
  void Close();
};

// Calls `visit` with each index entry of a bucket. DATA_LOSS naming the key
// for a malformed one.
absl::Status ReadBucketIndex(rocksdb::DB& db, rocksdb::ColumnFamilyHandle* handle,
                             const std::string& dir, const std::function<void(FrameInfo)>& visit);

// Opens the database in `dir` (created when absent): checks the
// write-ahead logs first (DATA_LOSS where they hold acknowledged frames),
// opens every bucket, checks the format marker and loads the index. The
// errors OpenRocksDbFrameStore documents, each naming `dir`.
absl::StatusOr<StoreDatabase> OpenStoreDatabase(const std::string& dir);

}  // namespace locus::storage::internal

#endif  // LOCUS_STORAGE_INTERNAL_ROCKSDB_DATABASE_H_
