#include "storage/rocksdb_frame_store.h"

#include <sys/statvfs.h>

#include <algorithm>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <iostream>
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
#include "rocksdb/db.h"
#include "rocksdb/iterator.h"
#include "rocksdb/listener.h"
#include "rocksdb/options.h"
#include "rocksdb/slice.h"
#include "rocksdb/table.h"
#include "rocksdb/write_batch.h"
#include "storage/internal/frame_index.h"
#include "storage/internal/open_recovery.h"
#include "storage/internal/record_format.h"
#include "storage/internal/same_frame.h"

namespace locus::storage {
namespace {

using internal::KeyForMessage;

// Small memtables bound the store's RAM (the open bucket's unflushed frames).
constexpr std::size_t kWriteBufferBytes = std::size_t{8} << 20;
constexpr uint64_t kMaxTotalWalBytes = uint64_t{32} << 20;
constexpr std::string_view kBucketPrefix = "bucket-";
// Free space the store leaves on its file system: a Put that would eat into
// it is refused. RocksDB then never meets a full disk mid-write: the packaged
// RocksDB 7.8 aborts the process (an assertion) when it appends to its log
// after a failed append. It covers the memtables' flush (2 x 8 MiB), the
// log's preallocated block and the manifest, with room to spare.
constexpr uint64_t kFreeSpaceReserveBytes = uint64_t{64} << 20;
// The default column family holds only this marker.
constexpr std::string_view kFormatKey = "locus-store-format";
// 3: records of kRecordFormatVersion 3.
constexpr std::string_view kFormatValue = "3";

absl::Status FromRocksDb(const rocksdb::Status& status, std::string_view context) {
  const std::string message =
      absl::StrCat(absl::string_view(context.data(), context.size()), ": ", status.ToString());
  if (status.IsNotFound()) return absl::NotFoundError(message);
  if (status.IsCorruption()) return absl::DataLossError(message);
  if (status.IsInvalidArgument()) return absl::InvalidArgumentError(message);
  if (status.IsNoSpace()) return absl::ResourceExhaustedError(message);
  if (status.IsIOError() || status.IsBusy() || status.IsTryAgain() || status.IsTimedOut()) {
    return absl::UnavailableError(message);
  }
  return absl::InternalError(message);
}

// "bucket-" and the start time as 16 hex digits, offset so that names sort
// as times do.
std::string BucketName(int64_t start_ns) {
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx",
                static_cast<unsigned long long>(static_cast<uint64_t>(start_ns) ^ (uint64_t{1} << 63)));
  return absl::StrCat(absl::string_view(kBucketPrefix.data(), kBucketPrefix.size()), hex);
}

std::optional<int64_t> ParseBucketName(const std::string& name) {
  if (!name.starts_with(kBucketPrefix) || name.size() != kBucketPrefix.size() + 16) {
    return std::nullopt;
  }
  uint64_t value = 0;
  for (std::size_t i = kBucketPrefix.size(); i < name.size(); ++i) {
    const char c = name[i];
    int digit = -1;
    if (c >= '0' && c <= '9') digit = c - '0';
    if (c >= 'a' && c <= 'f') digit = c - 'a' + 10;
    if (digit < 0) return std::nullopt;
    value = (value << 4) | static_cast<uint64_t>(digit);
  }
  return static_cast<int64_t>(value ^ (uint64_t{1} << 63));
}

rocksdb::ColumnFamilyOptions BucketOptions() {
  rocksdb::ColumnFamilyOptions options;
  // A bucket is written once (memtable flushes into L0 files) and dropped
  // whole: never compacted, so ~600 KB frames are never rewritten. (Blob
  // files would do the same but checksum each frame again with the slow
  // portable CRC of the packaged RocksDB; SST blocks use XXH3.)
  options.disable_auto_compactions = true;
  options.level0_file_num_compaction_trigger = 1 << 30;
  options.level0_slowdown_writes_trigger = 1 << 30;
  options.level0_stop_writes_trigger = 1 << 30;
  options.write_buffer_size = kWriteBufferBytes;
  options.max_write_buffer_number = 2;
  // Ranges in metres and 12-bit counts barely compress.
  options.compression = rocksdb::kNoCompression;
  rocksdb::BlockBasedTableOptions table;
  table.checksum = rocksdb::kXXH3;
  // Frames are cached decoded by the ImageQueue; a block cache (one per
  // column family by default) would hold them a second time.
  table.no_block_cache = true;
  options.table_factory.reset(rocksdb::NewBlockBasedTableFactory(table));
  return options;
}

// RocksDB's own recovery from a full disk polls for free space every few
// seconds; the store resumes the database itself (CheckWritable, Put) the
// moment a write can succeed again, and two recoveries may not overlap.
class ManualErrorRecovery final : public rocksdb::EventListener {
 public:
  void OnErrorRecoveryBegin(rocksdb::BackgroundErrorReason /*reason*/,
                            rocksdb::Status /*bg_error*/, bool* auto_recovery) override {
    *auto_recovery = false;
  }
};

rocksdb::DBOptions StoreDbOptions() {
  rocksdb::DBOptions options;
  options.listeners.push_back(std::make_shared<ManualErrorRecovery>());
  options.create_if_missing = true;
  options.create_missing_column_families = true;
  // A capped WAL: past this, RocksDB flushes the buckets holding the oldest
  // log so it can be deleted (closed buckets are flushed on closing anyway).
  options.max_total_wal_size = kMaxTotalWalBytes;
  options.WAL_ttl_seconds = 0;
  options.WAL_size_limit_MB = 0;
  options.keep_log_file_num = 2;
  options.max_log_file_size = 1 << 20;
  options.info_log_level = rocksdb::WARN_LEVEL;
  // A log may end inside a write (a crash mid-write: never acknowledged,
  // every Put is synced); any other damage fails the open. The default,
  // point-in-time recovery, would replay up to the damage and silently drop
  // every acknowledged frame after it.
  options.wal_recovery_mode = rocksdb::WALRecoveryMode::kTolerateCorruptedTailRecords;
  options.max_manifest_file_size = 4 << 20;
  return options;
}

struct Bucket {
  rocksdb::ColumnFamilyHandle* handle = nullptr;
  uint64_t frames = 0;
  uint64_t bytes = 0;
  int64_t newest_ns = std::numeric_limits<int64_t>::min();
};

class RocksDbFrameStore final : public FrameStore {
 public:
  RocksDbFrameStore(std::string dir, const RetentionPolicy& retention,
                    std::unique_ptr<rocksdb::DB> db, rocksdb::ColumnFamilyHandle* default_handle,
                    std::map<int64_t, Bucket> buckets, internal::FrameIndex index)
      : dir_(std::move(dir)),
        retention_(retention),
        limits_(BucketLimitsFor(retention)),
        db_(std::move(db)),
        default_handle_(default_handle),
        buckets_(std::move(buckets)),
        index_(std::move(index)) {}

  ~RocksDbFrameStore() override {
    // Every Put was synced; closing only releases files and the lock.
    for (auto& [start, bucket] : buckets_) db_->DestroyColumnFamilyHandle(bucket.handle).PermitUncheckedError();
    db_->DestroyColumnFamilyHandle(default_handle_).PermitUncheckedError();
    db_->Close().PermitUncheckedError();
  }

  absl::StatusOr<PutResult> Put(const core::PreprocessedFrame& frame) override {
    LOCUS_RETURN_IF_ERROR(internal::ValidateForStorage(frame));
    const std::string record = internal::EncodeFrameRecord(frame);
    const FrameInfo info = InfoOf(frame);
    const std::string index_value = internal::EncodeIndexValue(info, record.size());
    const FrameKey& key = info.key;
    const auto id = std::make_pair(key.source_id, key.frame_id);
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
      if (!stored.ok()) return stored.status();
      LOCUS_RETURN_IF_ERROR(internal::CheckSameFrame(stored->frame, frame.frame));
      return PutResult{};
    }
    absl::Status written = CheckFreeSpace(record.size());
    if (written.ok()) written = ResumeAfterWriteFailure();
    if (written.ok()) written = Write({key, info.acquired_ns, record.size()}, record, index_value);
    {
      std::lock_guard<std::mutex> lock(mu_);
      in_flight_.erase(id);
      if (!written.ok()) write_failed_ = true;
    }
    in_flight_cv_.notify_all();
    LOCUS_RETURN_IF_ERROR(written);
    PutResult result;
    result.newly_stored = true;
    result.record_bytes = record.size();
    // The frame is stored and acked whatever happens here; a bucket that
    // could not be dropped now is dropped by a later Put or the next open.
    if (absl::Status evicted = Evict(&result.evicted); !evicted.ok()) {
      std::cerr << "locus storage: warning: reclaiming: " << evicted << "\n";
    }
    return result;
  }

  absl::Status CheckWritable() override {
    LOCUS_RETURN_IF_ERROR(CheckFreeSpace(0));
    absl::Status resumed = ResumeAfterWriteFailure();
    if (resumed.ok()) {
      // DB::Resume is a no-op without a background error.
      const rocksdb::Status status = db_->Resume();
      if (!status.ok()) resumed = CannotWrite(status);
    }
    return resumed;
  }

  absl::StatusOr<core::PreprocessedFrame> Get(const FrameKey& key) const override {
    std::shared_lock<std::shared_mutex> buckets_lock(buckets_mu_);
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

  absl::StatusOr<std::vector<FrameInfo>> List() const override {
    std::shared_lock<std::shared_mutex> buckets_lock(buckets_mu_);
    std::vector<FrameInfo> infos;
    for (const auto& [start, bucket] : buckets_) {
      LOCUS_RETURN_IF_ERROR(ReadIndex(*db_, bucket.handle, dir_, [&](FrameInfo info) {
        infos.push_back(std::move(info));
      }));
    }
    std::sort(infos.begin(), infos.end(), internal::NewerThan);
    return infos;
  }

  StoreUsage Usage() const override {
    std::lock_guard<std::mutex> lock(mu_);
    return {index_.size(), index_.record_bytes()};
  }

  // Calls `visit` with each index entry of a bucket. DATA_LOSS naming the
  // key for a malformed one.
  template <typename Visit>
  static absl::Status ReadIndex(rocksdb::DB& db, rocksdb::ColumnFamilyHandle* handle,
                                const std::string& dir, Visit visit) {
    rocksdb::ReadOptions options;
    options.fill_cache = false;
    std::unique_ptr<rocksdb::Iterator> it(db.NewIterator(options, handle));
    const std::string prefix(1, internal::kIndexTag);
    for (it->Seek(prefix); it->Valid() && it->key().starts_with(prefix); it->Next()) {
      const std::string_view key(it->key().data(), it->key().size());
      absl::StatusOr<FrameKey> frame_key = internal::ParseKey(key, internal::kIndexTag);
      if (!frame_key.ok()) {
        return absl::DataLossError(
            absl::StrCat("rocksdb:", dir, ": index: ", frame_key.status().message()));
      }
      absl::StatusOr<FrameInfo> info =
          internal::DecodeIndexValue(std::string_view(it->value().data(), it->value().size()));
      if (info.ok() && info->key != *frame_key) {
        info = absl::DataLossError(absl::StrCat("holds frame ", KeyForMessage(info->key)));
      }
      if (!info.ok()) {
        return absl::DataLossError(absl::StrCat("rocksdb:", dir, ": index of frame ",
                                                KeyForMessage(*frame_key), ": ",
                                                info.status().message()));
      }
      visit(*std::move(info));
    }
    if (!it->status().ok()) {
      return FromRocksDb(it->status(), absl::StrCat("rocksdb:", dir, ": reading the index"));
    }
    return absl::OkStatus();
  }

  // Reclaims the oldest buckets while they lie wholly outside retention;
  // appends their frames' keys, oldest first.
  absl::Status Evict(std::vector<FrameKey>* evicted) {
    if (retention_.unlimited()) return absl::OkStatus();
    std::unique_lock<std::shared_mutex> buckets_lock(buckets_mu_);
    for (;;) {
      rocksdb::ColumnFamilyHandle* handle = nullptr;
      std::vector<FrameKey> keys;
      {
        std::lock_guard<std::mutex> lock(mu_);
        if (buckets_.empty()) return absl::OkStatus();
        const auto oldest = buckets_.begin();
        const Bucket& bucket = oldest->second;
        const bool empty_and_old = bucket.frames == 0 && buckets_.size() > 1;
        const std::optional<int64_t> newest_ns = index_.NewestAcquiredNs();
        if (!empty_and_old &&
            (!newest_ns.has_value() ||
             !OutsideRetention(retention_, index_.size() - bucket.frames,
                               index_.record_bytes() - bucket.bytes, bucket.newest_ns, *newest_ns))) {
          return absl::OkStatus();
        }
        const auto next = std::next(oldest);
        keys = index_.OldestBefore(next == buckets_.end() ? std::numeric_limits<int64_t>::max()
                                                          : next->first);
        for (const FrameKey& key : keys) index_.Erase(key);
        handle = bucket.handle;
        buckets_.erase(oldest);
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

 private:
  // The bucket a frame acquired at `acquired_ns` belongs to: the one with
  // the latest start not after it; buckets_.end() when it is older than all.
  std::map<int64_t, Bucket>::const_iterator BucketOfLocked(int64_t acquired_ns) const {
    auto it = buckets_.upper_bound(acquired_ns);
    if (it == buckets_.begin()) return buckets_.end();
    return std::prev(it);
  }

  // After a failed write: resumes the database (DB::Resume clears RocksDB's
  // background error once a flush succeeds again, which needs free space).
  // The failure while it lasts; OK when there was none.
  absl::Status ResumeAfterWriteFailure() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (!write_failed_) return absl::OkStatus();
    }
    const rocksdb::Status status = db_->Resume();
    if (!status.ok()) return CannotWrite(status);
    std::lock_guard<std::mutex> lock(mu_);
    write_failed_ = false;
    return absl::OkStatus();
  }

  // RESOURCE_EXHAUSTED when writing `bytes` would leave less than the
  // reserve free; OK when it would not, or when the free space is unknown.
  absl::Status CheckFreeSpace(uint64_t bytes) const {
    struct statvfs fs;
    if (::statvfs(dir_.c_str(), &fs) != 0) return absl::OkStatus();
    const uint64_t free_bytes = static_cast<uint64_t>(fs.f_bavail) * fs.f_frsize;
    if (free_bytes >= kFreeSpaceReserveBytes + bytes) return absl::OkStatus();
    return absl::ResourceExhaustedError(absl::StrCat(
        "rocksdb:", dir_, ": the store cannot write: ", free_bytes >> 20,
        " MiB free, and it keeps ", kFreeSpaceReserveBytes >> 20,
        " MiB free besides what it writes; the frame was not stored (it is taken again once "
        "space is freed)"));
  }

  absl::Status CannotWrite(const rocksdb::Status& status) const {
    return FromRocksDb(status, absl::StrCat("rocksdb:", dir_, ": the store cannot write"));
  }

  // True for a frame older than every bucket that would lie outside
  // retention as soon as it were stored.
  bool ReclaimedAtOnceLocked(int64_t acquired_ns) const {
    if (buckets_.empty() || acquired_ns >= buckets_.begin()->first) return false;
    const std::optional<int64_t> newest_ns = index_.NewestAcquiredNs();
    return newest_ns.has_value() &&
           OutsideRetention(retention_, index_.size(), index_.record_bytes(), acquired_ns,
                            *newest_ns);
  }

  // The bucket to write a frame to, or null when it needs a new one: it is
  // older than every bucket, or it would go to the open (newest) bucket but
  // is newer than all of it and the bucket is full.
  rocksdb::ColumnFamilyHandle* WritableBucketLocked(int64_t acquired_ns) const {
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
  absl::Status Write(const internal::IndexedFrame& frame, const std::string& record,
                     const std::string& index_value) {
    for (;;) {
      {
        std::shared_lock<std::shared_mutex> buckets_lock(buckets_mu_);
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
            return FromRocksDb(status, absl::StrCat("storing frame ", KeyForMessage(frame.key)));
          }
          {
            std::lock_guard<std::mutex> lock(mu_);
            index_.Insert(frame);
            Bucket& bucket = buckets_.find(BucketOfLocked(frame.acquired_ns)->first)->second;
            ++bucket.frames;
            bucket.bytes += frame.record_bytes;
            bucket.newest_ns = std::max(bucket.newest_ns, frame.acquired_ns);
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
  absl::Status OpenBucket(int64_t acquired_ns) {
    std::unique_lock<std::shared_mutex> buckets_lock(buckets_mu_);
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

  void FlushBucket(rocksdb::ColumnFamilyHandle* handle) {
    rocksdb::FlushOptions options;
    options.wait = true;
    // Best effort: an unflushed bucket costs WAL space, not data.
    if (const rocksdb::Status status = db_->Flush(options, handle); !status.ok()) {
      std::cerr << "locus storage: warning: flushing " << handle->GetName() << ": "
                << status.ToString() << "\n";
    }
  }

  const std::string dir_;
  const RetentionPolicy retention_;
  const BucketLimits limits_;
  const std::unique_ptr<rocksdb::DB> db_;
  rocksdb::ColumnFamilyHandle* const default_handle_;
  // Shared while reading or writing a bucket; exclusive to create or drop one.
  mutable std::shared_mutex buckets_mu_;
  mutable std::mutex mu_;
  std::condition_variable in_flight_cv_;
  std::map<int64_t, Bucket> buckets_;                     // by start; guarded by mu_
  internal::FrameIndex index_;                            // guarded by mu_
  std::set<std::pair<std::string, uint64_t>> in_flight_;  // guarded by mu_
  // A write failed and the database has not been resumed since.
  bool write_failed_ = false;  // guarded by mu_
};

// A new store gets the format marker; a store without it (format 1 kept
// raw frames in the default column family) or with another is refused.
absl::Status CheckFormat(rocksdb::DB& db, rocksdb::ColumnFamilyHandle* default_handle,
                         bool has_buckets, const std::string& dir) {
  std::string value;
  const rocksdb::Status status =
      db.Get(rocksdb::ReadOptions(), default_handle, rocksdb::Slice(kFormatKey.data(), kFormatKey.size()), &value);
  if (status.ok()) {
    if (value == kFormatValue) return absl::OkStatus();
    return absl::FailedPreconditionError(absl::StrCat("rocksdb:", dir, ": store format ", value,
                                                      ", this server reads format ",
                                                      absl::string_view(kFormatValue.data(), kFormatValue.size())));
  }
  if (!status.IsNotFound()) return FromRocksDb(status, absl::StrCat("rocksdb:", dir, ": opening"));
  std::unique_ptr<rocksdb::Iterator> it(db.NewIterator(rocksdb::ReadOptions(), default_handle));
  it->SeekToFirst();
  if (has_buckets || it->Valid()) {
    return absl::FailedPreconditionError(absl::StrCat(
        "rocksdb:", dir,
        ": a store of format 1 (raw frames); this server reads format ",
        absl::string_view(kFormatValue.data(), kFormatValue.size()),
        ": move it away and re-send the frames"));
  }
  rocksdb::WriteOptions options;
  options.sync = true;
  const rocksdb::Status put =
      db.Put(options, default_handle, rocksdb::Slice(kFormatKey.data(), kFormatKey.size()),
             rocksdb::Slice(kFormatValue.data(), kFormatValue.size()));
  if (!put.ok()) return FromRocksDb(put, absl::StrCat("rocksdb:", dir, ": writing the format marker"));
  // Unflushed, the marker would pin every WAL file from now on.
  const rocksdb::Status flushed = db.Flush(rocksdb::FlushOptions(), default_handle);
  if (!flushed.ok()) {
    return FromRocksDb(flushed, absl::StrCat("rocksdb:", dir, ": flushing the format marker"));
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<std::unique_ptr<FrameStore>> OpenRocksDbFrameStore(const std::string& dir,
                                                                  const RetentionPolicy& retention) {
  LOCUS_RETURN_IF_ERROR(ValidateRetentionPolicy(retention));
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) {
    return absl::FailedPreconditionError(
        absl::StrCat("rocksdb:", dir, ": cannot create the directory: ", error.message()));
  }
  const rocksdb::DBOptions db_options = StoreDbOptions();
  std::vector<std::string> names;
  if (!rocksdb::DB::ListColumnFamilies(db_options, dir, &names).ok() || names.empty()) {
    names = {rocksdb::kDefaultColumnFamilyName};  // a new store
  }
  std::vector<rocksdb::ColumnFamilyDescriptor> descriptors;
  std::vector<int64_t> starts;
  for (const std::string& name : names) {
    if (name == rocksdb::kDefaultColumnFamilyName) {
      descriptors.emplace_back(name, rocksdb::ColumnFamilyOptions());
      starts.push_back(0);
      continue;
    }
    const std::optional<int64_t> start = ParseBucketName(name);
    if (!start.has_value()) {
      return absl::FailedPreconditionError(
          absl::StrCat("rocksdb:", dir, ": unexpected column family \"", name, "\""));
    }
    descriptors.emplace_back(name, BucketOptions());
    starts.push_back(*start);
  }
  const internal::WalCheck wal = internal::CheckWriteAheadLogs(dir);
  if (!wal.damage.empty()) return internal::DamagedStoreError(dir, wal, absl::OkStatus());
  std::vector<rocksdb::ColumnFamilyHandle*> handles;
  rocksdb::DB* raw_db = nullptr;
  const rocksdb::Status status = rocksdb::DB::Open(db_options, dir, descriptors, &handles, &raw_db);
  if (!status.ok()) {
    const absl::Status error = FromRocksDb(status, "opening");
    if (error.code() == absl::StatusCode::kDataLoss) return internal::DamagedStoreError(dir, wal, error);
    return FromRocksDb(status, absl::StrCat("rocksdb:", dir, ": opening"));
  }
  std::unique_ptr<rocksdb::DB> db(raw_db);
  for (const std::string& torn : wal.torn_writes) {
    std::cerr << "locus storage: rocksdb:" << dir << ": dropped an incomplete last write, never "
              << "acknowledged (a crash mid-write): " << torn << "\n";
  }

  rocksdb::ColumnFamilyHandle* default_handle = nullptr;
  std::map<int64_t, Bucket> buckets;
  for (std::size_t i = 0; i < handles.size(); ++i) {
    if (descriptors[i].name == rocksdb::kDefaultColumnFamilyName) {
      default_handle = handles[i];
    } else {
      buckets[starts[i]].handle = handles[i];
    }
  }
  const auto close = [&] {
    for (rocksdb::ColumnFamilyHandle* handle : handles) {
      db->DestroyColumnFamilyHandle(handle).PermitUncheckedError();
    }
    db->Close().PermitUncheckedError();
  };
  absl::Status loaded = CheckFormat(*db, default_handle, !buckets.empty(), dir);
  internal::FrameIndex index;
  for (auto it = buckets.begin(); loaded.ok() && it != buckets.end(); ++it) {
    Bucket& bucket = it->second;
    loaded = RocksDbFrameStore::ReadIndex(*db, bucket.handle, dir, [&](const FrameInfo& info) {
      index.Insert({info.key, info.acquired_ns, info.stored_bytes});
      ++bucket.frames;
      bucket.bytes += info.stored_bytes;
      bucket.newest_ns = std::max(bucket.newest_ns, info.acquired_ns);
    });
  }
  if (!loaded.ok()) {
    close();
    if (loaded.code() == absl::StatusCode::kDataLoss) {
      return internal::DamagedStoreError(dir, wal, loaded);
    }
    return loaded;
  }
  auto store = std::make_unique<RocksDbFrameStore>(dir, retention, std::move(db), default_handle,
                                                   std::move(buckets), std::move(index));
  // A tighter policy than the last run's reclaims at once.
  std::vector<FrameKey> evicted;
  LOCUS_RETURN_IF_ERROR(store->Evict(&evicted));
  return store;
}

}  // namespace locus::storage
