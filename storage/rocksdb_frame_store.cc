#include "storage/rocksdb_frame_store.h"

#include <condition_variable>
#include <filesystem>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <system_error>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/status_macros.h"
#include "rocksdb/db.h"
#include "rocksdb/iterator.h"
#include "rocksdb/options.h"
#include "rocksdb/slice.h"
#include "rocksdb/write_batch.h"
#include "storage/internal/frame_index.h"
#include "storage/internal/record_format.h"

namespace locus::storage {
namespace {

using internal::KeyForMessage;

// Frames are ~260 KB: keep them in blob files so compactions move keys only.
constexpr uint64_t kMinBlobBytes = 16 * 1024;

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

class RocksDbFrameStore final : public FrameStore {
 public:
  RocksDbFrameStore(std::string dir, std::unique_ptr<rocksdb::DB> db, internal::FrameIndex index)
      : dir_(std::move(dir)), db_(std::move(db)), index_(std::move(index)) {}

  ~RocksDbFrameStore() override {
    // Every Put was synced; Close() only releases files and the lock.
    db_->Close().PermitUncheckedError();
  }

  absl::StatusOr<bool> Put(const core::RangeFrame& frame) override {
    LOCUS_RETURN_IF_ERROR(core::ValidateRangeFrame(frame));
    const FrameKey key{frame.source_id, frame.frame_id};
    const auto id = std::make_pair(key.source_id, key.frame_id);
    {
      // Claim the key: a concurrent Put of the same key waits for this one
      // to finish, then sees it in the index.
      std::unique_lock<std::mutex> lock(mu_);
      in_flight_cv_.wait(lock, [&] { return !in_flight_.contains(id); });
      if (index_.Contains(key)) return false;
      in_flight_.insert(id);
    }
    // Writes of different keys proceed concurrently (RocksDB groups their
    // syncs); the record and its index entry land atomically.
    rocksdb::WriteBatch batch;
    rocksdb::Status status =
        batch.Put(internal::RecordKey(key), internal::EncodeFrameRecord(frame));
    if (status.ok()) {
      status = batch.Put(internal::IndexKey(key), internal::EncodeIndexValue(frame.acquired_ns));
    }
    if (status.ok()) {
      rocksdb::WriteOptions options;
      options.sync = true;
      status = db_->Write(options, &batch);
    }
    {
      std::lock_guard<std::mutex> lock(mu_);
      in_flight_.erase(id);
      if (status.ok()) index_.Insert({key, frame.acquired_ns});
    }
    in_flight_cv_.notify_all();
    if (!status.ok())
      return FromRocksDb(status, absl::StrCat("storing frame ", KeyForMessage(key)));
    return true;
  }

  absl::StatusOr<core::RangeFrame> Get(const FrameKey& key) const override {
    rocksdb::PinnableSlice value;
    const rocksdb::Status status = db_->Get(rocksdb::ReadOptions(), db_->DefaultColumnFamily(),
                                            internal::RecordKey(key), &value);
    if (status.IsNotFound()) {
      return absl::NotFoundError(absl::StrCat("frame ", KeyForMessage(key), " is not stored"));
    }
    if (!status.ok())
      return FromRocksDb(status, absl::StrCat("reading frame ", KeyForMessage(key)));
    return internal::DecodeFrameRecord(std::string_view(value.data(), value.size()), key);
  }

  absl::StatusOr<std::vector<FrameSummary>> List() const override {
    std::lock_guard<std::mutex> lock(mu_);
    return index_.NewestFirst();
  }

 private:
  const std::string dir_;
  const std::unique_ptr<rocksdb::DB> db_;
  mutable std::mutex mu_;
  std::condition_variable in_flight_cv_;
  internal::FrameIndex index_;                            // guarded by mu_
  std::set<std::pair<std::string, uint64_t>> in_flight_;  // guarded by mu_
};

absl::StatusOr<internal::FrameIndex> LoadIndex(rocksdb::DB& db, const std::string& dir) {
  internal::FrameIndex index;
  rocksdb::ReadOptions options;
  options.fill_cache = false;
  std::unique_ptr<rocksdb::Iterator> it(db.NewIterator(options));
  const std::string prefix(1, internal::kIndexTag);
  for (it->Seek(prefix); it->Valid() && it->key().starts_with(prefix); it->Next()) {
    const std::string_view key(it->key().data(), it->key().size());
    absl::StatusOr<FrameKey> frame_key = internal::ParseKey(key, internal::kIndexTag);
    if (!frame_key.ok()) {
      return absl::DataLossError(
          absl::StrCat("rocksdb:", dir, ": index: ", frame_key.status().message()));
    }
    absl::StatusOr<int64_t> acquired_ns =
        internal::DecodeIndexValue(std::string_view(it->value().data(), it->value().size()));
    if (!acquired_ns.ok()) {
      return absl::DataLossError(absl::StrCat("rocksdb:", dir, ": index of frame ",
                                              KeyForMessage(*frame_key), ": ",
                                              acquired_ns.status().message()));
    }
    index.Insert({*std::move(frame_key), *acquired_ns});
  }
  if (!it->status().ok()) {
    return FromRocksDb(it->status(), absl::StrCat("rocksdb:", dir, ": loading the index"));
  }
  return index;
}

}  // namespace

absl::StatusOr<std::unique_ptr<FrameStore>> OpenRocksDbFrameStore(const std::string& dir) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) {
    return absl::FailedPreconditionError(
        absl::StrCat("rocksdb:", dir, ": cannot create the directory: ", error.message()));
  }
  rocksdb::Options options;
  options.create_if_missing = true;
  options.enable_blob_files = true;
  options.min_blob_size = kMinBlobBytes;
  options.enable_blob_garbage_collection = true;
  rocksdb::DB* raw_db = nullptr;
  const rocksdb::Status status = rocksdb::DB::Open(options, dir, &raw_db);
  if (!status.ok()) return FromRocksDb(status, absl::StrCat("rocksdb:", dir, ": opening"));
  std::unique_ptr<rocksdb::DB> db(raw_db);
  LOCUS_ASSIGN_OR_RETURN(internal::FrameIndex index, LoadIndex(*db, dir));
  return std::make_unique<RocksDbFrameStore>(dir, std::move(db), std::move(index));
}

}  // namespace locus::storage
