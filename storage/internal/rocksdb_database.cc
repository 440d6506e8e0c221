#include "storage/internal/rocksdb_database.h"

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <optional>
#include <utility>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "program/logging.h"
#include "rocksdb/cache.h"
#include "rocksdb/filter_policy.h"
#include "rocksdb/iterator.h"
#include "rocksdb/listener.h"
#include "rocksdb/slice.h"
#include "rocksdb/table.h"
#include "storage/internal/open_recovery.h"
#include "storage/internal/record_format.h"

namespace locus::storage::internal {
namespace {

// Small memtables bound the store's RAM (the open bucket's unflushed frames).
constexpr std::size_t kWriteBufferBytes = std::size_t{8} << 20;
constexpr uint64_t kMaxTotalWalBytes = uint64_t{32} << 20;
constexpr std::size_t kBlockCacheBytes = std::size_t{2} << 20;
constexpr std::string_view kBucketPrefix = "bucket-";
// The default column family holds only this marker.
constexpr std::string_view kFormatKey = "locus-store-format";
// 5: records of kRecordFormatVersion 5, 4 or 3 (and index entries of version
// 4, 3 or 2). A store of format 4 or 3 is read, and marked 5 when opened: from
// then on it may hold records (any number of legs) a reader of format 4 would
// take for damage.
constexpr std::string_view kFormatValue = "5";
constexpr std::string_view kFormatValueBeforeLegLists = "4";
constexpr std::string_view kFormatValueBeforeReceiveTimes = "3";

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

// RocksDB's own recovery from a full disk polls for free space every few
// seconds; the store resumes the database itself (CheckWritable, Put) the
// moment a write can succeed again, and two recoveries may not overlap.
class ManualErrorRecovery final : public rocksdb::EventListener {
 public:
  void OnErrorRecoveryBegin(rocksdb::BackgroundErrorReason /*reason*/, rocksdb::Status /*bg_error*/,
                            bool* auto_recovery) override {
    *auto_recovery = false;
  }
};

rocksdb::DBOptions StoreDbOptions() {
  rocksdb::DBOptions options;
  options.listeners.push_back(std::make_shared<ManualErrorRecovery>());
  options.info_log = StderrRocksDbLogger();
  options.create_if_missing = true;
  options.create_missing_column_families = true;
  // A capped WAL: past this, RocksDB flushes the buckets holding the oldest
  // log so it can be deleted (closed buckets are flushed on closing anyway).
  options.max_total_wal_size = kMaxTotalWalBytes;
  options.WAL_ttl_seconds = 0;
  options.WAL_size_limit_MB = 0;
  options.info_log_level = rocksdb::WARN_LEVEL;
  // A log may end inside a write (a crash mid-write: never acknowledged,
  // every Put is synced); any other damage fails the open. The default,
  // point-in-time recovery, would replay up to the damage and silently drop
  // every acknowledged frame after it.
  options.wal_recovery_mode = rocksdb::WALRecoveryMode::kTolerateCorruptedTailRecords;
  options.max_manifest_file_size = 4 << 20;
  return options;
}

// A new store gets the format marker; a store without it (format 1 kept
// raw frames in the default column family) or with another is refused.
absl::Status CheckFormat(rocksdb::DB& db, rocksdb::ColumnFamilyHandle* default_handle,
                         bool has_buckets, const std::string& dir) {
  const rocksdb::Slice key(kFormatKey.data(), kFormatKey.size());
  // Synced and flushed: unflushed, the marker would pin every WAL file.
  const auto mark = [&]() -> absl::Status {
    rocksdb::WriteOptions options;
    options.sync = true;
    const rocksdb::Status put = db.Put(options, default_handle, key,
                                       rocksdb::Slice(kFormatValue.data(), kFormatValue.size()));
    if (!put.ok()) {
      return FromRocksDb(put, absl::StrCat("rocksdb:", dir, ": writing the format marker"));
    }
    const rocksdb::Status flushed = db.Flush(rocksdb::FlushOptions(), default_handle);
    if (!flushed.ok()) {
      return FromRocksDb(flushed, absl::StrCat("rocksdb:", dir, ": flushing the format marker"));
    }
    return absl::OkStatus();
  };
  std::string value;
  const rocksdb::Status status = db.Get(rocksdb::ReadOptions(), default_handle, key, &value);
  if (status.ok()) {
    if (value == kFormatValue) return absl::OkStatus();
    if (value == kFormatValueBeforeReceiveTimes || value == kFormatValueBeforeLegLists) {
      return mark();
    }
    return absl::FailedPreconditionError(
        absl::StrCat("rocksdb:", dir, ": store format ", value, ", this server reads format ",
                     absl::string_view(kFormatValue.data(), kFormatValue.size())));
  }
  if (!status.IsNotFound()) return FromRocksDb(status, absl::StrCat("rocksdb:", dir, ": opening"));
  std::unique_ptr<rocksdb::Iterator> it(db.NewIterator(rocksdb::ReadOptions(), default_handle));
  it->SeekToFirst();
  if (has_buckets || it->Valid()) {
    return absl::FailedPreconditionError(absl::StrCat(
        "rocksdb:", dir, ": a store of format 1 (raw frames); this server reads format ",
        absl::string_view(kFormatValue.data(), kFormatValue.size()),
        ": move it away and re-send the frames"));
  }
  return mark();
}

}  // namespace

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

namespace {

program::LogLevel LevelOf(rocksdb::InfoLogLevel level) {
  switch (level) {
    case rocksdb::DEBUG_LEVEL:
      return program::LogLevel::kDebug;
    case rocksdb::INFO_LEVEL:
    case rocksdb::HEADER_LEVEL:
      return program::LogLevel::kInfo;
    case rocksdb::WARN_LEVEL:
      return program::LogLevel::kWarning;
    default:  // ERROR_LEVEL, FATAL_LEVEL
      return program::LogLevel::kError;
  }
}

// RocksDB's warnings and errors as the program's log events "rocksdb"
// (StderrRocksDbLogger), so --log_format=json keeps the whole stderr JSON.
class StderrLogger final : public rocksdb::Logger {
 public:
  StderrLogger() : rocksdb::Logger(rocksdb::WARN_LEVEL) {}
  void Logv(const char* format, va_list args) override { Logv(rocksdb::INFO_LEVEL, format, args); }
  void Logv(const rocksdb::InfoLogLevel level, const char* format, va_list args) override {
    if (level < GetInfoLogLevel()) return;
    char message[1024];
    std::vsnprintf(message, sizeof(message), format, args);
    absl::string_view text = absl::StripTrailingAsciiWhitespace(message);
    program::Log(LevelOf(level), "rocksdb", {{"message", text}});
  }
};

}  // namespace

std::shared_ptr<rocksdb::Logger> StderrRocksDbLogger() {
  static const std::shared_ptr<rocksdb::Logger> logger = std::make_shared<StderrLogger>();
  return logger;
}

// "bucket-" and the start time as 16 hex digits, offset so that names sort
// as times do.
std::string BucketName(int64_t start_ns) {
  char hex[17];
  std::snprintf(
      hex, sizeof(hex), "%016llx",
      static_cast<unsigned long long>(static_cast<uint64_t>(start_ns) ^ (uint64_t{1} << 63)));
  return absl::StrCat(absl::string_view(kBucketPrefix.data(), kBucketPrefix.size()), hex);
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
  // Every never-compacted L0 file spans nearly the whole key range, so
  // without a filter a Get reads and checksums the nearest record of every
  // newer file of the bucket before its own (storage_rocksdb_frame_read_cost_test).
  table.filter_policy.reset(rocksdb::NewBloomFilterPolicy(10));
  // Frames are cached decoded by the ImageQueue, so the block cache holds
  // only the block a Get is reading: its record is pinned there and decoded
  // in place. Without a block cache RocksDB read the block into one buffer
  // and copied the record into another (two ~600 KB buffers faulted in per
  // frame read); with it, 400 foothold maps over the soak's store took 15%
  // less server CPU. One cache for every bucket and store of the process.
  static const std::shared_ptr<rocksdb::Cache> kPinningCache =
      rocksdb::NewLRUCache(kBlockCacheBytes);
  table.block_cache = kPinningCache;
  options.table_factory.reset(rocksdb::NewBlockBasedTableFactory(table));
  return options;
}

void StoreDatabase::Close() {
  if (db == nullptr) return;
  for (auto& [start, bucket] : buckets)
    db->DestroyColumnFamilyHandle(bucket.handle).PermitUncheckedError();
  if (default_handle != nullptr)
    db->DestroyColumnFamilyHandle(default_handle).PermitUncheckedError();
  db->Close().PermitUncheckedError();
  db.reset();
  default_handle = nullptr;
  buckets.clear();
}

absl::Status ReadBucketIndex(rocksdb::DB& db, rocksdb::ColumnFamilyHandle* handle,
                             const std::string& dir, const std::function<void(FrameInfo)>& visit) {
  rocksdb::ReadOptions options;
  options.fill_cache = false;
  std::unique_ptr<rocksdb::Iterator> it(db.NewIterator(options, handle));
  const std::string prefix(1, kIndexTag);
  for (it->Seek(prefix); it->Valid() && it->key().starts_with(prefix); it->Next()) {
    const std::string_view key(it->key().data(), it->key().size());
    absl::StatusOr<FrameKey> frame_key = ParseKey(key, kIndexTag);
    if (!frame_key.ok()) {
      return absl::DataLossError(
          absl::StrCat("rocksdb:", dir, ": index: ", frame_key.status().message()));
    }
    absl::StatusOr<FrameInfo> info =
        DecodeIndexValue(std::string_view(it->value().data(), it->value().size()));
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

absl::StatusOr<StoreDatabase> OpenStoreDatabase(const std::string& dir) {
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
  const WalCheck wal = CheckWriteAheadLogs(dir);
  if (!wal.damage.empty()) return DamagedStoreError(dir, wal, absl::OkStatus());
  std::vector<rocksdb::ColumnFamilyHandle*> handles;
  rocksdb::DB* raw_db = nullptr;
  const rocksdb::Status status = rocksdb::DB::Open(db_options, dir, descriptors, &handles, &raw_db);
  if (!status.ok()) {
    const absl::Status error = FromRocksDb(status, "opening");
    if (error.code() == absl::StatusCode::kDataLoss) return DamagedStoreError(dir, wal, error);
    return FromRocksDb(status, absl::StrCat("rocksdb:", dir, ": opening"));
  }
  std::unique_ptr<rocksdb::DB> db(raw_db);
  for (const std::string& torn : wal.torn_writes) {
    program::Log(program::LogLevel::kWarning, "torn_write_dropped",
                 {{"store", absl::StrCat("rocksdb:", dir)},
                  {"message", absl::StrCat("dropped an incomplete last write, never acknowledged "
                                           "(a crash mid-write): ",
                                           torn)}});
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
  FrameIndex index;
  for (auto it = buckets.begin(); loaded.ok() && it != buckets.end(); ++it) {
    Bucket& bucket = it->second;
    loaded = ReadBucketIndex(*db, bucket.handle, dir, [&](const FrameInfo& info) {
      index.Insert({info.key, info.acquired_ns, info.stored_bytes, info.received_ns});
      ++bucket.frames;
      bucket.bytes += info.stored_bytes;
      bucket.newest_ns = std::max(bucket.newest_ns, info.acquired_ns);
      bucket.newest_received_ns = std::max(bucket.newest_received_ns, info.received_ns);
    });
  }
  if (!loaded.ok()) {
    close();
    if (loaded.code() == absl::StatusCode::kDataLoss) return DamagedStoreError(dir, wal, loaded);
    return loaded;
  }
  StoreDatabase opened;
  opened.db = std::move(db);
  opened.default_handle = default_handle;
  opened.buckets = std::move(buckets);
  opened.index = std::move(index);
  return opened;
}

}  // namespace locus::storage::internal
