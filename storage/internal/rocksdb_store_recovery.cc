#include <sys/statvfs.h>

#include <algorithm>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <shared_mutex>
#include <string>
#include <system_error>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/status_macros.h"
#include "program/logging.h"
#include "rocksdb/db.h"
#include "rocksdb/options.h"
#include "rocksdb/write_batch.h"
#include "storage/internal/frame_index.h"
#include "storage/internal/record_format.h"
#include "storage/internal/rocksdb_database.h"
#include "storage/internal/rocksdb_frame_store_impl.h"
#include "storage/internal/same_frame.h"
#include "storage/internal/write_probe.h"

namespace locus::storage::internal {
namespace {

// Free space the store leaves on its file system: a Put that would eat into
// it is refused, so a filling disk refuses frames before RocksDB's own
// writes fail. It covers the memtables' flush (2 x 8 MiB), the log's
// preallocated block and the manifest, with room to spare.
constexpr uint64_t kFreeSpaceReserveBytes = uint64_t{64} << 20;

}  // namespace

absl::Status RocksDbFrameStore::CheckWritable() {
  LOCUS_RETURN_IF_ERROR(CheckFreeSpace(0));
  // DB::Resume is a no-op without a background error.
  return Recover();
}

// After a failed write: resumes the database (DB::Resume clears RocksDB's
// background error once a flush succeeds again, which needs free space).
// The failure while it lasts; OK when there was none.
absl::Status RocksDbFrameStore::ResumeAfterWriteFailure() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!write_failed_) return absl::OkStatus();
  }
  LOCUS_RETURN_IF_ERROR(Recover());
  std::lock_guard<std::mutex> lock(mu_);
  write_failed_ = false;
  return absl::OkStatus();
}

// Resumes the database: OK once a write can succeed again. DB::Resume
// does for a failed flush or a full disk; after any other failed log
// write RocksDB stops the database for good (a "fatal" error), so the
// store reopens it, once its directory takes writes again (ReopenStopped).
// Until then what it holds stays readable; every frame it acknowledged is
// on disk, synced, and comes back with the reopened database.
absl::Status RocksDbFrameStore::Recover() {
  rocksdb::Status status;
  {
    std::shared_lock<std::shared_mutex> buckets_lock(buckets_mu_);
    bool stopped = false;
    {
      std::lock_guard<std::mutex> lock(mu_);
      stopped = stopped_;
    }
    if (!stopped) {
      LOCUS_RETURN_IF_ERROR(CheckOpen());
      status = db_->Resume();
      if (status.ok()) return absl::OkStatus();
      if (status.severity() < rocksdb::Status::Severity::kFatalError) {
        return CannotWrite(status);
      }
      std::lock_guard<std::mutex> lock(mu_);
      stopped_ = true;
      stop_reason_ = status.ToString();
    }
  }
  return ReopenStopped();
}

// Closes the stopped database and opens it again, once a probe write to
// the directory succeeds; meanwhile UNAVAILABLE with the stop's cause.
// Reads wait for the reopening (well under a second); a reopening that
// fails leaves the store closed, every call UNAVAILABLE, until the next
// succeeds.
absl::Status RocksDbFrameStore::ReopenStopped() {
  std::string reason;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!stopped_) return absl::OkStatus();  // reopened meanwhile
    reason = stop_reason_;
  }
  if (absl::Status probed = internal::ProbeWritable(dir_); !probed.ok()) {
    return absl::Status(probed.code(),
                        absl::StrCat("rocksdb:", dir_, ": the store cannot write: ", reason,
                                     "; probing the directory: ", probed.message(),
                                     "; the frame was not stored (it is taken again once the "
                                     "directory takes writes)"));
  }
  std::unique_lock<std::shared_mutex> buckets_lock(buckets_mu_);
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!stopped_) return absl::OkStatus();
  }
  CloseDatabase();
  absl::StatusOr<internal::StoreDatabase> reopened = internal::OpenStoreDatabase(dir_);
  if (!reopened.ok()) {
    return absl::UnavailableError(absl::StrCat("rocksdb:", dir_,
                                               ": the store cannot write: ", reason,
                                               "; reopening it: ", reopened.status().message()));
  }
  program::Log(program::LogLevel::kInfo, "store_reopened",
               {{"store", absl::StrCat("rocksdb:", dir_)},
                {"message", absl::StrCat("reopened after a failed write (", reason,
                                         "): the store writes again")}});
  std::lock_guard<std::mutex> lock(mu_);
  db_ = std::move(reopened->db);
  default_handle_ = reopened->default_handle;
  buckets_ = std::move(reopened->buckets);
  index_ = std::move(reopened->index);
  stopped_ = false;
  return absl::OkStatus();
}

// Closes the database (null afterwards). Callers hold buckets_mu_
// exclusively, or are the destructor.
void RocksDbFrameStore::CloseDatabase() {
  internal::StoreDatabase database;
  database.db = std::move(db_);
  database.default_handle = default_handle_;
  database.buckets = std::move(buckets_);
  database.Close();
  default_handle_ = nullptr;
  buckets_.clear();
}

// UNAVAILABLE while the database is closed (a reopening failed). Callers
// hold buckets_mu_.
absl::Status RocksDbFrameStore::CheckOpen() const {
  if (db_ != nullptr) return absl::OkStatus();
  return absl::UnavailableError(
      absl::StrCat("rocksdb:", dir_,
                   ": the store is closed: reopening it after a failed write did not succeed yet"));
}

// RESOURCE_EXHAUSTED when writing `bytes` would leave less than the
// reserve free; OK when it would not, or when the free space is unknown.
absl::Status RocksDbFrameStore::CheckFreeSpace(uint64_t bytes) const {
  struct statvfs fs;
  if (::statvfs(dir_.c_str(), &fs) != 0) return absl::OkStatus();
  const uint64_t free_bytes = static_cast<uint64_t>(fs.f_bavail) * fs.f_frsize;
  if (free_bytes >= kFreeSpaceReserveBytes + bytes) return absl::OkStatus();
  return absl::ResourceExhaustedError(absl::StrCat(
      "rocksdb:", dir_, ": the store cannot write: ", free_bytes >> 20, " MiB free, and it keeps ",
      kFreeSpaceReserveBytes >> 20,
      " MiB free besides what it writes; the frame was not stored (it is taken again once "
      "space is freed)"));
}

absl::Status RocksDbFrameStore::CannotWrite(const rocksdb::Status& status) const {
  return FromRocksDb(status, absl::StrCat("rocksdb:", dir_, ": the store cannot write"));
}

}  // namespace locus::storage::internal
