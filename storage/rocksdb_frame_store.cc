#include "storage/rocksdb_frame_store.h"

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

namespace locus::storage {
namespace internal {

absl::StatusOr<PutResult> RocksDbFrameStore::Put(const core::PreprocessedFrame& frame) {
  LOCUS_RETURN_IF_ERROR(internal::ValidateForStorage(frame));
  const int64_t received_ns = ReceivedNow(clock_);
  const std::string record = internal::EncodeFrameRecord(frame, received_ns);
  FrameInfo info = InfoOf(frame);
  info.received_ns = received_ns;
  const std::string index_value = internal::EncodeIndexValue(info, record.size());
  const FrameKey& key = info.key;
  const auto id = std::make_pair(key.source_id, key.frame_id);
  bool replacing = false;  // a damaged record under the key
  for (;;) {
    {
      // Claim the key: a concurrent Put of the same key waits for this one
      // to finish, then sees it in the index.
      std::unique_lock<std::mutex> lock(mu_);
      in_flight_cv_.wait(lock, [&] { return !in_flight_.contains(id); });
      if (!index_.Contains(key)) {
        if (ReclaimedAtOnceLocked(info.acquired_ns)) {
          return ReclaimedAtOnceError(KeyForMessage(key), info.acquired_ns);
        }
        in_flight_.insert(id);
        break;
      }
    }
    absl::StatusOr<core::PreprocessedFrame> stored = Get(key);
    if (absl::IsNotFound(stored.status())) continue;  // reclaimed meanwhile: store it anew
    if (absl::IsDataLoss(stored.status())) {
      // Damaged: a re-send of the frame its index entry names replaces it.
      const absl::Status same = CheckIndexedAs(info);
      if (absl::IsNotFound(same)) continue;
      LOCUS_RETURN_IF_ERROR(same);
      std::unique_lock<std::mutex> lock(mu_);
      in_flight_cv_.wait(lock, [&] { return !in_flight_.contains(id); });
      if (!index_.Contains(key)) continue;
      in_flight_.insert(id);
      replacing = true;
      break;
    }
    if (!stored.ok()) return stored.status();
    LOCUS_RETURN_IF_ERROR(internal::CheckSameFrame(stored->frame, frame.frame));
    return PutResult{};
  }
  absl::Status written = CheckFreeSpace(record.size());
  if (written.ok()) written = ResumeAfterWriteFailure();
  if (written.ok()) {
    written = Write({key, info.acquired_ns, record.size(), received_ns}, record, index_value);
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    in_flight_.erase(id);
    if (!written.ok()) write_failed_ = true;
  }
  in_flight_cv_.notify_all();
  LOCUS_RETURN_IF_ERROR(written);
  PutResult result;
  result.newly_stored = true;
  result.replaced_damaged = replacing;
  result.record_bytes = record.size();
  result.received_ns = received_ns;
  // The frame is stored and acked whatever happens here; a bucket that
  // could not be dropped now is dropped by a later Put or the next open.
  if (absl::Status evicted = Evict(&result.evicted); !evicted.ok()) {
    program::Log(program::LogLevel::kWarning, "store_reclaim_failed",
                 {{"store", absl::StrCat("rocksdb:", dir_)}, {"message", evicted.ToString()}});
  }
  return result;
}

// OK when the index entry of `sent.key` names the frame `sent` describes
// (CheckSameIndexedFrame); NOT_FOUND when it is no longer indexed; the
// entry's read error otherwise.
absl::Status RocksDbFrameStore::CheckIndexedAs(const FrameInfo& sent) const {
  std::shared_lock<std::shared_mutex> buckets_lock(buckets_mu_);
  LOCUS_RETURN_IF_ERROR(CheckOpen());
  rocksdb::ColumnFamilyHandle* handle = nullptr;
  {
    std::lock_guard<std::mutex> lock(mu_);
    const std::optional<internal::IndexedFrame> found = index_.Find(sent.key);
    if (found.has_value()) handle = BucketOfLocked(found->acquired_ns)->second.handle;
  }
  const std::string where = absl::StrCat("index entry of frame ", KeyForMessage(sent.key));
  if (handle == nullptr) return absl::NotFoundError(absl::StrCat(where, ": not indexed"));
  std::string value;
  const rocksdb::Status status =
      db_->Get(rocksdb::ReadOptions(), handle, internal::IndexKey(sent.key), &value);
  if (!status.ok()) return FromRocksDb(status, absl::StrCat("reading the ", where));
  const absl::StatusOr<FrameInfo> indexed = internal::DecodeIndexValue(value);
  if (!indexed.ok()) {
    return absl::DataLossError(absl::StrCat(where, ": ", indexed.status().message()));
  }
  return internal::CheckSameIndexedFrame(*indexed, sent);
}

absl::StatusOr<core::PreprocessedFrame> RocksDbFrameStore::Get(const FrameKey& key) const {
  std::shared_lock<std::shared_mutex> buckets_lock(buckets_mu_);
  LOCUS_RETURN_IF_ERROR(CheckOpen());
  rocksdb::ColumnFamilyHandle* handle = nullptr;
  {
    std::lock_guard<std::mutex> lock(mu_);
    const std::optional<internal::IndexedFrame> found = index_.Find(key);
    if (found.has_value()) handle = BucketOfLocked(found->acquired_ns)->second.handle;
  }
  if (handle == nullptr) {
    return absl::NotFoundError(absl::StrCat("frame ", KeyForMessage(key), " is not stored"));
  }
  rocksdb::PinnableSlice value;
  const rocksdb::Status status =
      db_->Get(rocksdb::ReadOptions(), handle, internal::RecordKey(key), &value);
  if (status.IsNotFound()) {
    return absl::DataLossError(
        absl::StrCat("frame ", KeyForMessage(key), " is indexed but its record is missing"));
  }
  if (!status.ok()) {
    return FromRocksDb(status, absl::StrCat("reading frame ", KeyForMessage(key)));
  }
  return internal::DecodeFrameRecord(std::string_view(value.data(), value.size()), key);
}

absl::StatusOr<std::vector<FrameInfo>> RocksDbFrameStore::List() const {
  std::shared_lock<std::shared_mutex> buckets_lock(buckets_mu_);
  LOCUS_RETURN_IF_ERROR(CheckOpen());
  std::vector<FrameInfo> infos;
  for (const auto& [start, bucket] : buckets_) {
    LOCUS_RETURN_IF_ERROR(internal::ReadBucketIndex(
        *db_, bucket.handle, dir_, [&](FrameInfo info) { infos.push_back(std::move(info)); }));
  }
  std::sort(infos.begin(), infos.end(), internal::NewerThan);
  return infos;
}

StoreUsage RocksDbFrameStore::Usage() const {
  std::lock_guard<std::mutex> lock(mu_);
  return {index_.size(), index_.record_bytes()};
}

// Reclaims buckets while one lies wholly outside retention
// (ReclaimableBucketLocked); appends their frames' keys, oldest first.
absl::Status RocksDbFrameStore::Evict(std::vector<FrameKey>* evicted) {
  if (retention_.unlimited()) return absl::OkStatus();
  std::unique_lock<std::shared_mutex> buckets_lock(buckets_mu_);
  LOCUS_RETURN_IF_ERROR(CheckOpen());
  for (;;) {
    rocksdb::ColumnFamilyHandle* handle = nullptr;
    std::vector<FrameKey> keys;
    {
      std::lock_guard<std::mutex> lock(mu_);
      const auto victim = ReclaimableBucketLocked();
      if (victim == buckets_.end()) return absl::OkStatus();
      const auto next = std::next(victim);
      keys = index_.AcquiredIn(
          victim == buckets_.begin() ? std::numeric_limits<int64_t>::min() : victim->first,
          next == buckets_.end() ? std::numeric_limits<int64_t>::max() : next->first);
      for (const FrameKey& key : keys) index_.Erase(key);
      handle = victim->second.handle;
      buckets_.erase(victim);
    }
    // Dropping a column family deletes its files: the space is back now,
    // not after some compaction.
    const std::string name = handle->GetName();
    const rocksdb::Status dropped = db_->DropColumnFamily(handle);
    db_->DestroyColumnFamilyHandle(handle).PermitUncheckedError();
    evicted->insert(evicted->end(), keys.begin(), keys.end());
    if (!dropped.ok()) {
      return FromRocksDb(dropped, absl::StrCat("rocksdb:", dir_, ": dropping ", name));
    }
  }
}

// The bucket a frame acquired at `acquired_ns` belongs to: the one with
// the latest start not after it; buckets_.end() when it is older than all.
std::map<int64_t, Bucket>::const_iterator RocksDbFrameStore::BucketOfLocked(
    int64_t acquired_ns) const {
  auto it = buckets_.upper_bound(acquired_ns);
  if (it == buckets_.begin()) return buckets_.end();
  return std::prev(it);
}

// True for a frame older than every bucket that would lie outside
// retention as soon as it were stored (received now, it is never outside
// the age limit).
bool RocksDbFrameStore::ReclaimedAtOnceLocked(int64_t acquired_ns) const {
  if (buckets_.empty() || acquired_ns >= buckets_.begin()->first) return false;
  return !index_.empty() && OutsideSizeRetention(retention_, index_.size(), index_.record_bytes());
}

// The bucket to reclaim next, or buckets_.end(): the oldest when it is
// empty (and not the only one) or the frames acquired after it fill a
// size limit; else the first whose frames were all received longer ago
// than the age limit before the newest receive time (a replayed log's
// frames, acquired long ago, sit in old buckets but age as received).
std::map<int64_t, Bucket>::iterator RocksDbFrameStore::ReclaimableBucketLocked() {
  if (buckets_.empty()) return buckets_.end();
  const auto oldest = buckets_.begin();
  const Bucket& first = oldest->second;
  if (first.frames == 0 && buckets_.size() > 1) return oldest;
  if (first.frames > 0 && OutsideSizeRetention(retention_, index_.size() - first.frames,
                                               index_.record_bytes() - first.bytes)) {
    return oldest;
  }
  const std::optional<int64_t> newest_received_ns = index_.NewestReceivedNs();
  if (!newest_received_ns.has_value()) return buckets_.end();
  for (auto it = buckets_.begin(); it != buckets_.end(); ++it) {
    if (it->second.frames > 0 &&
        OutsideAgeRetention(retention_, it->second.newest_received_ns, *newest_received_ns)) {
      return it;
    }
  }
  return buckets_.end();
}

// The bucket to write a frame to, or null when it needs a new one: it is
// older than every bucket, or it would go to the open (newest) bucket but
// is newer than all of it and the bucket is full.
rocksdb::ColumnFamilyHandle* RocksDbFrameStore::WritableBucketLocked(int64_t acquired_ns) const {
  const auto it = BucketOfLocked(acquired_ns);
  if (it == buckets_.end()) return nullptr;
  const Bucket& bucket = it->second;
  const bool is_open = std::next(it) == buckets_.end();
  if (is_open && bucket.frames > 0 && acquired_ns > bucket.newest_ns &&
      (acquired_ns - it->first >= limits_.max_span_ns || bucket.bytes >= limits_.max_bytes ||
       bucket.frames >= limits_.max_frames)) {
    return nullptr;
  }
  return bucket.handle;
}

// Writes the record and its index entry atomically and synced into the
// frame's bucket, opening a new bucket when needed, and indexes the frame.
absl::Status RocksDbFrameStore::Write(const internal::IndexedFrame& frame,
                                      const std::string& record, const std::string& index_value) {
  for (;;) {
    {
      std::shared_lock<std::shared_mutex> buckets_lock(buckets_mu_);
      LOCUS_RETURN_IF_ERROR(CheckOpen());
      rocksdb::ColumnFamilyHandle* handle = nullptr;
      bool closed_bucket = false;
      {
        std::lock_guard<std::mutex> lock(mu_);
        handle = WritableBucketLocked(frame.acquired_ns);
        closed_bucket = handle != nullptr && handle != buckets_.rbegin()->second.handle;
      }
      if (handle != nullptr) {
        // Reserved up front: a ~500 KB record would otherwise regrow
        // (and copy) the batch's buffer as it is appended.
        rocksdb::WriteBatch batch(record.size() + index_value.size() + 256);
        rocksdb::Status status = batch.Put(handle, internal::RecordKey(frame.key), record);
        if (status.ok()) status = batch.Put(handle, internal::IndexKey(frame.key), index_value);
        if (status.ok()) {
          rocksdb::WriteOptions options;
          options.sync = true;
          status = db_->Write(options, &batch);
        }
        if (!status.ok()) {
          return FromRocksDb(
              status, absl::StrCat("rocksdb:", dir_, ": the store cannot write: storing frame ",
                                   KeyForMessage(frame.key)));
        }
        {
          std::lock_guard<std::mutex> lock(mu_);
          // A damaged record replaced in place (Put): its entry goes first.
          if (const std::optional<internal::IndexedFrame> old = index_.Find(frame.key)) {
            Bucket& held = buckets_.find(BucketOfLocked(old->acquired_ns)->first)->second;
            --held.frames;
            held.bytes -= old->record_bytes;
            index_.Erase(frame.key);
          }
          index_.Insert(frame);
          Bucket& bucket = buckets_.find(BucketOfLocked(frame.acquired_ns)->first)->second;
          ++bucket.frames;
          bucket.bytes += frame.record_bytes;
          bucket.newest_ns = std::max(bucket.newest_ns, frame.acquired_ns);
          bucket.newest_received_ns = std::max(bucket.newest_received_ns, frame.received_ns);
        }
        // A late frame in a closed bucket would pin the WAL: flush it too.
        if (closed_bucket) FlushBucket(handle);
        return absl::OkStatus();
      }
    }
    LOCUS_RETURN_IF_ERROR(OpenBucket(frame.acquired_ns));
  }
}

// Starts the bucket of a frame acquired at `acquired_ns`; when that closes
// the open bucket, flushes it first, so the WAL holds only the open
// bucket's frames and is deleted as it flushes.
absl::Status RocksDbFrameStore::OpenBucket(int64_t acquired_ns) {
  std::unique_lock<std::shared_mutex> buckets_lock(buckets_mu_);
  LOCUS_RETURN_IF_ERROR(CheckOpen());
  rocksdb::ColumnFamilyHandle* closing = nullptr;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (WritableBucketLocked(acquired_ns) != nullptr) return absl::OkStatus();  // opened meanwhile
    if (BucketOfLocked(acquired_ns) != buckets_.end()) closing = buckets_.rbegin()->second.handle;
  }
  if (closing != nullptr) FlushBucket(closing);
  rocksdb::ColumnFamilyHandle* handle = nullptr;
  const std::string name = BucketName(acquired_ns);
  const rocksdb::Status status = db_->CreateColumnFamily(BucketOptions(), name, &handle);
  if (!status.ok()) {
    return FromRocksDb(status, absl::StrCat("rocksdb:", dir_, ": creating ", name));
  }
  std::lock_guard<std::mutex> lock(mu_);
  buckets_[acquired_ns].handle = handle;
  return absl::OkStatus();
}

void RocksDbFrameStore::FlushBucket(rocksdb::ColumnFamilyHandle* handle) {
  rocksdb::FlushOptions options;
  options.wait = true;
  // Best effort: an unflushed bucket costs WAL space, not data.
  if (const rocksdb::Status status = db_->Flush(options, handle); !status.ok()) {
    program::Log(program::LogLevel::kWarning, "store_flush_failed",
                 {{"store", absl::StrCat("rocksdb:", dir_)},
                  {"bucket", handle->GetName()},
                  {"message", status.ToString()}});
  }
}

}  // namespace internal

absl::StatusOr<std::unique_ptr<FrameStore>> OpenRocksDbFrameStore(const std::string& dir,
                                                                  const RetentionPolicy& retention,
                                                                  ReceiveClock clock) {
  LOCUS_RETURN_IF_ERROR(ValidateRetentionPolicy(retention));
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) {
    return absl::FailedPreconditionError(
        absl::StrCat("rocksdb:", dir, ": cannot create the directory: ", error.message()));
  }
  LOCUS_ASSIGN_OR_RETURN(internal::StoreDatabase database, internal::OpenStoreDatabase(dir));
  auto store = std::make_unique<internal::RocksDbFrameStore>(dir, retention, std::move(clock),
                                                             std::move(database));
  // A tighter policy than the last run's reclaims at once.
  std::vector<FrameKey> evicted;
  LOCUS_RETURN_IF_ERROR(store->Evict(&evicted));
  return store;
}

}  // namespace locus::storage
