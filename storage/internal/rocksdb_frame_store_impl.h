#ifndef LOCUS_STORAGE_INTERNAL_ROCKSDB_FRAME_STORE_IMPL_H_
#define LOCUS_STORAGE_INTERNAL_ROCKSDB_FRAME_STORE_IMPL_H_

// The RocksDB frame store (OpenRocksDbFrameStore), one class in two files
// by idea: rocksdb_frame_store.cc stores, reads and reclaims frames in time
// buckets; internal/rocksdb_store_recovery.cc keeps the store writable (the
// free-space reserve, resuming or reopening the database after a failed
// write, closing it).

#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <shared_mutex>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "rocksdb/db.h"
#include "storage/frame_store.h"
#include "storage/internal/frame_index.h"
#include "storage/internal/rocksdb_database.h"
#include "storage/retention_policy.h"

namespace locus::storage::internal {

class RocksDbFrameStore final : public FrameStore {
 public:
  RocksDbFrameStore(std::string dir, const RetentionPolicy& retention, ReceiveClock clock,
                    internal::StoreDatabase database)
      : dir_(std::move(dir)),
        retention_(retention),
        clock_(std::move(clock)),
        limits_(BucketLimitsFor(retention)),
        db_(std::move(database.db)),
        default_handle_(database.default_handle),
        buckets_(std::move(database.buckets)),
        index_(std::move(database.index)) {}

  ~RocksDbFrameStore() override { CloseDatabase(); }

  absl::StatusOr<PutResult> Put(const core::PreprocessedFrame& frame) override;

  // OK when the index entry of `sent.key` names the frame `sent` describes
  // (CheckSameIndexedFrame); NOT_FOUND when it is no longer indexed; the
  // entry's read error otherwise.
  absl::Status CheckIndexedAs(const FrameInfo& sent) const;

  absl::Status CheckWritable() override;

  absl::StatusOr<core::PreprocessedFrame> Get(const FrameKey& key) const override;

  absl::StatusOr<std::vector<FrameInfo>> List() const override;

  StoreUsage Usage() const override;

  // Reclaims buckets while one lies wholly outside retention
  // (ReclaimableBucketLocked); appends their frames' keys, oldest first.
  absl::Status Evict(std::vector<FrameKey>* evicted);

 private:
  // The bucket a frame acquired at `acquired_ns` belongs to: the one with
  // the latest start not after it; buckets_.end() when it is older than all.
  std::map<int64_t, Bucket>::const_iterator BucketOfLocked(int64_t acquired_ns) const;

  // After a failed write: resumes the database (DB::Resume clears RocksDB's
  // background error once a flush succeeds again, which needs free space).
  // The failure while it lasts; OK when there was none.
  absl::Status ResumeAfterWriteFailure();

  // Resumes the database: OK once a write can succeed again. DB::Resume
  // does for a failed flush or a full disk; after any other failed log
  // write RocksDB stops the database for good (a "fatal" error), so the
  // store reopens it, once its directory takes writes again (ReopenStopped).
  // Until then what it holds stays readable; every frame it acknowledged is
  // on disk, synced, and comes back with the reopened database.
  absl::Status Recover();

  // Closes the stopped database and opens it again, once a probe write to
  // the directory succeeds; meanwhile UNAVAILABLE with the stop's cause.
  // Reads wait for the reopening (well under a second); a reopening that
  // fails leaves the store closed, every call UNAVAILABLE, until the next
  // succeeds.
  absl::Status ReopenStopped();

  // Closes the database (null afterwards). Callers hold buckets_mu_
  // exclusively, or are the destructor.
  void CloseDatabase();

  // UNAVAILABLE while the database is closed (a reopening failed). Callers
  // hold buckets_mu_.
  absl::Status CheckOpen() const;

  // RESOURCE_EXHAUSTED when writing `bytes` would leave less than the
  // reserve free; OK when it would not, or when the free space is unknown.
  absl::Status CheckFreeSpace(uint64_t bytes) const;

  absl::Status CannotWrite(const rocksdb::Status& status) const;

  // True for a frame older than every bucket that would lie outside
  // retention as soon as it were stored (received now, it is never outside
  // the age limit).
  bool ReclaimedAtOnceLocked(int64_t acquired_ns) const;

  // The bucket to reclaim next, or buckets_.end(): the oldest when it is
  // empty (and not the only one) or the frames acquired after it fill a
  // size limit; else the first whose frames were all received longer ago
  // than the age limit before the newest receive time (a replayed log's
  // frames, acquired long ago, sit in old buckets but age as received).
  std::map<int64_t, Bucket>::iterator ReclaimableBucketLocked();

  // The bucket to write a frame to, or null when it needs a new one: it is
  // older than every bucket, or it would go to the open (newest) bucket but
  // is newer than all of it and the bucket is full.
  rocksdb::ColumnFamilyHandle* WritableBucketLocked(int64_t acquired_ns) const;

  // Writes the record and its index entry atomically and synced into the
  // frame's bucket, opening a new bucket when needed, and indexes the frame.
  absl::Status Write(const internal::IndexedFrame& frame, const std::string& record,
                     const std::string& index_value);

  // Starts the bucket of a frame acquired at `acquired_ns`; when that closes
  // the open bucket, flushes it first, so the WAL holds only the open
  // bucket's frames and is deleted as it flushes.
  absl::Status OpenBucket(int64_t acquired_ns);

  void FlushBucket(rocksdb::ColumnFamilyHandle* handle);

  const std::string dir_;
  const RetentionPolicy retention_;
  const ReceiveClock clock_;
  const BucketLimits limits_;
  // Swapped (reopened) only with buckets_mu_ held exclusively.
  std::unique_ptr<rocksdb::DB> db_;
  rocksdb::ColumnFamilyHandle* default_handle_;
  // Shared while using the database or reading or writing a bucket;
  // exclusive to create or drop a bucket or to reopen the database.
  mutable std::shared_mutex buckets_mu_;
  mutable std::mutex mu_;
  std::condition_variable in_flight_cv_;
  std::map<int64_t, Bucket> buckets_;                     // by start; guarded by mu_
  internal::FrameIndex index_;                            // guarded by mu_
  std::set<std::pair<std::string, uint64_t>> in_flight_;  // guarded by mu_
  // A write failed and the database has not been resumed since.
  bool write_failed_ = false;  // guarded by mu_
  // RocksDB stopped the database for good after a failed log write (why, in
  // stop_reason_): it is reopened (ReopenStopped).
  bool stopped_ = false;     // guarded by mu_
  std::string stop_reason_;  // guarded by mu_
};

}  // namespace locus::storage::internal

#endif  // LOCUS_STORAGE_INTERNAL_ROCKSDB_FRAME_STORE_IMPL_H_
