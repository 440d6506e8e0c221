#include "storage/store_salvage.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdarg>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <memory>
#include <system_error>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/status_macros.h"
#include "rocksdb/db.h"
#include "rocksdb/env.h"
#include "rocksdb/options.h"
#include "storage/internal/record_format.h"
#include "storage/internal/store_contents.h"
#include "storage/rocksdb_frame_store.h"

namespace locus::storage {
namespace {

using internal::KeyForMessage;

// RocksDB's LOCK file, held (fcntl, as RocksDB does) while checking or
// repairing, so that a running server's store is never touched.
class StoreLock {
 public:
  static absl::StatusOr<StoreLock> Acquire(const std::string& dir) {
    const std::string path = dir + "/LOCK";
    const int fd = ::open(path.c_str(), O_RDWR);
    if (fd < 0) {
      return absl::UnavailableError(
          absl::StrCat(dir, ": cannot open LOCK: ", std::strerror(errno)));
    }
    struct flock lock = {};
    lock.l_type = F_WRLCK;
    lock.l_whence = SEEK_SET;
    if (::fcntl(fd, F_SETLK, &lock) != 0) {
      ::close(fd);
      return absl::UnavailableError(absl::StrCat(
          dir, ": the store is open in another process (a running locus-server?); stop it first"));
    }
    return StoreLock(fd);
  }
  StoreLock(StoreLock&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
  StoreLock& operator=(StoreLock&&) = delete;
  ~StoreLock() {
    if (fd_ >= 0) ::close(fd_);
  }

 private:
  explicit StoreLock(int fd) : fd_(fd) {}
  int fd_;
};

// Keeps RocksDB's info log out of the store directory: verify writes nothing.
class DiscardingLogger final : public rocksdb::Logger {
 public:
  using rocksdb::Logger::Logv;
  void Logv(const char* /*format*/, va_list /*ap*/) override {}
};

// Opens the store read-only with the recovery rules of the normal open.
absl::Status CheckOpens(const std::string& dir) {
  rocksdb::DBOptions options;
  options.wal_recovery_mode = rocksdb::WALRecoveryMode::kTolerateCorruptedTailRecords;
  options.info_log = std::make_shared<DiscardingLogger>();
  std::vector<std::string> names;
  rocksdb::Status status = rocksdb::DB::ListColumnFamilies(options, dir, &names);
  if (!status.ok()) return absl::DataLossError(status.ToString());
  std::vector<rocksdb::ColumnFamilyDescriptor> descriptors;
  descriptors.reserve(names.size());
  for (const std::string& name : names)
    descriptors.emplace_back(name, rocksdb::ColumnFamilyOptions());
  std::vector<rocksdb::ColumnFamilyHandle*> handles;
  rocksdb::DB* raw_db = nullptr;
  status = rocksdb::DB::OpenForReadOnly(options, dir, descriptors, &handles, &raw_db);
  if (!status.ok()) return absl::DataLossError(status.ToString());
  std::unique_ptr<rocksdb::DB> db(raw_db);
  for (rocksdb::ColumnFamilyHandle* handle : handles) {
    db->DestroyColumnFamilyHandle(handle).PermitUncheckedError();
  }
  db->Close().PermitUncheckedError();
  return absl::OkStatus();
}

FrameKey KeyOf(const std::pair<std::string, uint64_t>& id) { return {id.first, id.second}; }

StoreCheck CheckContents(const std::string& dir, const internal::StoreContents& contents) {
  StoreCheck check;
  check.dir = dir;
  check.damaged_files = contents.damaged_files;
  check.torn_writes = contents.torn_writes;
  for (const auto& [id, record] : contents.records) {
    if (record.deleted) continue;
    const auto index = contents.index.find(id);
    if (!record.decoded.ok()) {
      check.corrupt.push_back({KeyOf(id), std::string(record.decoded.message())});
      continue;
    }
    ++check.ok_frames;
    ++check.ok_frames_by_source[id.first];
    if (index == contents.index.end() || index->second.deleted) {
      check.index_damaged.push_back({KeyOf(id), "no index entry"});
    } else if (!index->second.decoded.ok()) {
      check.index_damaged.push_back({KeyOf(id), std::string(index->second.decoded.message())});
    }
  }
  for (const internal::StoreContents::DamagedWrite& write : contents.damaged_writes) {
    const auto record = contents.records.find({write.key.source_id, write.key.frame_id});
    if (record != contents.records.end() && !record->second.deleted) continue;  // a copy survived
    check.unreadable.push_back(
        {write.key, absl::StrCat("in a damaged write (", write.where, ")",
                                 write.unverified ? "; key read from the damaged bytes" : "")});
  }
  for (const auto& [id, entry] : contents.index) {
    const auto record = contents.records.find(id);
    if (!entry.deleted && (record == contents.records.end() || record->second.deleted)) {
      check.unreadable.push_back({KeyOf(id), "indexed, but no readable record in any file"});
    }
  }
  return check;
}

absl::Status CheckIsStore(const std::string& dir) {
  std::error_code error;
  if (!std::filesystem::exists(std::filesystem::path(dir) / "CURRENT", error)) {
    return absl::NotFoundError(absl::StrCat(dir, ": not a RocksDB store (no CURRENT file)"));
  }
  return absl::OkStatus();
}

// `dir` without a trailing separator, so that names beside it are siblings.
std::string Normalized(const std::string& dir) {
  std::string path = std::filesystem::path(dir).lexically_normal().string();
  while (path.size() > 1 && path.back() == '/') path.pop_back();
  return path;
}

std::string DamagedName(const std::string& dir) {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char stamp[32];
  std::strftime(stamp, sizeof(stamp), "%Y%m%dT%H%M%SZ", &utc);
  std::string name = absl::StrCat(dir, ".damaged-", stamp);
  for (int n = 2; std::filesystem::exists(name); ++n)
    name = absl::StrCat(dir, ".damaged-", stamp, "-", n);
  return name;
}

// Writes every intact record into a new store at `out`, oldest first (so
// that the time buckets come out as a live store's would).
absl::StatusOr<uint64_t> WriteSalvagedStore(const internal::StoreContents& contents,
                                            const std::string& out) {
  std::vector<std::pair<int64_t, std::pair<std::string, uint64_t>>> order;
  for (const auto& [id, record] : contents.records) {
    if (!record.deleted && record.decoded.ok()) order.push_back({record.acquired_ns, id});
  }
  std::sort(order.begin(), order.end());
  LOCUS_ASSIGN_OR_RETURN(std::unique_ptr<FrameStore> store, OpenRocksDbFrameStore(out));
  uint64_t kept = 0;
  for (const auto& [acquired_ns, id] : order) {
    const FrameKey key = KeyOf(id);
    LOCUS_ASSIGN_OR_RETURN(const core::PreprocessedFrame frame,
                           internal::LoadFoundRecord(key, contents.records.at(id)));
    LOCUS_RETURN_IF_ERROR(store->Put(frame).status());
    ++kept;
  }
  return kept;
}

}  // namespace

bool StoreCheck::healthy() const {
  return open_status.ok() && corrupt.empty() && unreadable.empty() && index_damaged.empty() &&
         damaged_files.empty();
}

absl::StatusOr<StoreCheck> VerifyRocksDbStore(const std::string& dir) {
  LOCUS_RETURN_IF_ERROR(CheckIsStore(dir));
  LOCUS_ASSIGN_OR_RETURN(const StoreLock lock, StoreLock::Acquire(dir));
  LOCUS_ASSIGN_OR_RETURN(const internal::StoreContents contents, internal::ReadStoreContents(dir));
  StoreCheck check = CheckContents(dir, contents);
  check.open_status = CheckOpens(dir);
  return check;
}

absl::StatusOr<StoreRepair> RepairRocksDbStore(const std::string& dir_arg) {
  const std::string dir = Normalized(dir_arg);
  LOCUS_RETURN_IF_ERROR(CheckIsStore(dir));
  StoreRepair repair;
  {
    LOCUS_ASSIGN_OR_RETURN(const StoreLock lock, StoreLock::Acquire(dir));
    LOCUS_ASSIGN_OR_RETURN(const internal::StoreContents contents,
                           internal::ReadStoreContents(dir));
    repair.check = CheckContents(dir, contents);
    repair.check.open_status = CheckOpens(dir);
    repair.frames_kept = repair.check.ok_frames;
    if (repair.check.healthy()) return repair;

    repair.lost = repair.check.corrupt;
    repair.lost.insert(repair.lost.end(), repair.check.unreadable.begin(),
                       repair.check.unreadable.end());
    // A previous repair that stopped half way left only its own output here.
    const std::string salvaged = dir + ".repairing";
    std::error_code error;
    std::filesystem::remove_all(salvaged, error);
    LOCUS_ASSIGN_OR_RETURN(repair.frames_kept, WriteSalvagedStore(contents, salvaged));
    repair.damaged_dir = DamagedName(dir);
    std::filesystem::rename(dir, repair.damaged_dir, error);
    if (error) {
      return absl::UnavailableError(absl::StrCat("moving ", dir, " to ", repair.damaged_dir, ": ",
                                                 error.message(), "; the salvaged store is in ",
                                                 salvaged));
    }
    std::filesystem::rename(salvaged, dir, error);
    if (error) {
      return absl::UnavailableError(absl::StrCat("moving ", salvaged, " to ", dir, ": ",
                                                 error.message(), "; the damaged store is in ",
                                                 repair.damaged_dir));
    }
  }
  repair.rebuilt = true;
  return repair;
}

std::string SalvageAdvice(const std::string& dir) {
  return absl::StrCat("run `locus-store verify ", dir,
                      "` for a report of every frame, and `locus-store repair ", dir,
                      "` to rebuild the store from every readable frame (the damaged files are "
                      "kept beside it)");
}

namespace {

void AppendProblems(const char* title, const std::vector<FrameProblem>& problems,
                    std::string* out) {
  if (problems.empty()) return;
  absl::StrAppend(out, title, " (", problems.size(), "):\n");
  for (const FrameProblem& problem : problems) {
    absl::StrAppend(out, "  ", KeyForMessage(problem.key), ": ", problem.problem, "\n");
  }
}

void AppendLines(const char* title, const std::vector<std::string>& lines, std::string* out) {
  if (lines.empty()) return;
  absl::StrAppend(out, title, " (", lines.size(), "):\n");
  for (const std::string& line : lines) absl::StrAppend(out, "  ", line, "\n");
}

}  // namespace

std::string FormatStoreCheck(const StoreCheck& check) {
  std::string out = absl::StrCat("store ", check.dir, "\n");
  absl::StrAppend(&out, "opens: ",
                  check.open_status.ok() ? std::string("yes")
                                         : absl::StrCat("no: ", check.open_status.message()),
                  "\n");
  absl::StrAppend(&out, "frames: ", check.ok_frames, " ok, ", check.corrupt.size(), " corrupt, ",
                  check.unreadable.size(), " unreadable, ", check.index_damaged.size(),
                  " with a damaged index entry\n");
  for (const auto& [source, frames] : check.ok_frames_by_source) {
    absl::StrAppend(&out, "  source \"", source, "\": ", frames, " ok\n");
  }
  AppendProblems("corrupt records (Get answers DATA_LOSS)", check.corrupt, &out);
  AppendProblems("unreadable frames", check.unreadable, &out);
  AppendProblems("damaged index entries (repair rebuilds them from the record)",
                 check.index_damaged, &out);
  AppendLines("damaged stretches of files", check.damaged_files, &out);
  AppendLines("incomplete last writes (never acknowledged; dropped on open)", check.torn_writes,
              &out);
  absl::StrAppend(&out, check.healthy() ? "healthy\n" : "DAMAGED\n");
  return out;
}

std::string FormatStoreRepair(const StoreRepair& repair) {
  std::string out = FormatStoreCheck(repair.check);
  if (!repair.rebuilt) {
    absl::StrAppend(&out, "nothing to repair: the store is left as it was\n");
    return out;
  }
  absl::StrAppend(&out, "repaired: ", repair.frames_kept, " frames kept in ", repair.check.dir,
                  ", ", repair.lost.size(), " lost\n");
  AppendProblems("lost frames", repair.lost, &out);
  absl::StrAppend(&out, "the damaged store's files are in ", repair.damaged_dir, "\n");
  return out;
}

}  // namespace locus::storage
