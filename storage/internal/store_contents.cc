#include "storage/internal/store_contents.h"

#include <algorithm>
#include <filesystem>
#include <memory>
#include <system_error>

#include "absl/strings/str_cat.h"
#include "core/status_macros.h"
#include "storage/internal/byte_reading.h"
#include "storage/internal/record_format.h"
#include "storage/internal/table_scan.h"
#include "storage/internal/wal_scan.h"

namespace locus::storage::internal {
namespace {

using Id = std::pair<std::string, uint64_t>;

// RocksDB's rule (the larger sequence number wins), and between copies of
// one write (a log and the table it was flushed to) the intact one.
template <typename Found>
bool Supersedes(const Found& candidate, const Found& current) {
  if (candidate.sequence != current.sequence) return candidate.sequence > current.sequence;
  return candidate.decoded.ok() && !current.decoded.ok();
}

template <typename Found>
void Keep(const Id& id, Found found, std::map<Id, Found>* kept) {
  const auto it = kept->find(id);
  if (it == kept->end()) {
    kept->emplace(id, std::move(found));
  } else if (Supersedes(found, it->second)) {
    it->second = std::move(found);
  }
}

// Sorts one key/value of either file kind into the contents.
class ContentsBuilder {
 public:
  explicit ContentsBuilder(StoreContents* contents) : contents_(contents) {}

  // `region_file` set: the value lies verbatim at `offset` in that file.
  void Add(std::string_view key, uint64_t sequence, bool is_value, std::string_view value,
           const std::string& region_file, uint64_t offset) {
    if (absl::StatusOr<FrameKey> frame = ParseKey(key, kRecordTag); frame.ok()) {
      AddRecord(*frame, sequence, is_value, value, region_file, offset);
    } else if (absl::StatusOr<FrameKey> indexed = ParseKey(key, kIndexTag); indexed.ok()) {
      FoundIndexEntry entry{sequence, !is_value, absl::OkStatus()};
      if (is_value) {
        absl::StatusOr<FrameInfo> info = DecodeIndexValue(value);
        if (info.ok() && info->key != *indexed) {
          info = absl::DataLossError(absl::StrCat("holds frame ", KeyForMessage(info->key)));
        }
        entry.decoded = info.status();
      }
      Keep({indexed->source_id, indexed->frame_id}, std::move(entry), &contents_->index);
    }
    // Anything else (the format marker) is not a frame's.
  }

 private:
  void AddRecord(const FrameKey& key, uint64_t sequence, bool is_value, std::string_view value,
                 const std::string& region_file, uint64_t offset) {
    FoundRecord record;
    record.sequence = sequence;
    record.deleted = !is_value;
    if (is_value) {
      absl::StatusOr<core::PreprocessedFrame> frame = DecodeFrameRecord(value, key);
      record.decoded = frame.status();
      if (frame.ok()) record.acquired_ns = frame->frame.acquired_ns;
      if (region_file.empty()) {
        record.log_bytes = std::make_shared<const std::string>(value);
      } else {
        record.file = region_file;
        record.offset = offset;
        record.bytes = value.size();
      }
    }
    Keep({key.source_id, key.frame_id}, std::move(record), &contents_->records);
  }

  StoreContents* contents_;
};

std::string FileName(const std::filesystem::path& path) { return path.filename().string(); }

absl::Status ReadLog(const std::filesystem::path& path, ContentsBuilder* builder,
                     StoreContents* contents) {
  LOCUS_ASSIGN_OR_RETURN(const WalScan scan, ScanWal(path.string(), [&](const WalWrite& write) {
                           builder->Add(write.key, write.sequence, !write.is_delete, write.value,
                                        "", 0);
                         }));
  for (const WalDamage& damage : scan.damage) {
    contents->damaged_files.push_back(
        absl::StrCat(FileName(path), ": ", DescribeWalDamage(damage)));
    for (const std::string& key : damage.keys) {
      absl::StatusOr<FrameKey> frame = ParseKey(key, kRecordTag);
      if (!frame.ok()) continue;
      contents->damaged_writes.push_back({*frame,
                                          absl::StrCat(FileName(path), ": offset ", damage.offset),
                                          damage.keys_unverified});
    }
  }
  if (scan.torn_tail.has_value()) {
    contents->torn_writes.push_back(
        absl::StrCat(FileName(path), ": ", DescribeWalDamage(*scan.torn_tail)));
  }
  return absl::OkStatus();
}

absl::Status ReadTable(const std::filesystem::path& path, ContentsBuilder* builder,
                       StoreContents* contents) {
  const std::string file = path.string();
  LOCUS_ASSIGN_OR_RETURN(const TableScan scan, ScanTable(file, [&](const TableEntry& entry) {
                           builder->Add(entry.user_key, entry.sequence, entry.is_value, entry.value,
                                        file, entry.value_offset);
                         }));
  for (const TableDamage& damage : scan.damage) {
    contents->damaged_files.push_back(absl::StrCat(FileName(path), ": offset ", damage.offset, ", ",
                                                   damage.bytes, " bytes: ", damage.reason));
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<StoreContents> ReadStoreContents(const std::string& dir) {
  StoreContents contents;
  ContentsBuilder builder(&contents);
  std::error_code error;
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir, error)) {
    files.push_back(entry.path());
  }
  if (error) return absl::UnavailableError(absl::StrCat(dir, ": cannot list: ", error.message()));
  std::sort(files.begin(), files.end());
  for (const std::filesystem::path& path : files) {
    if (path.extension() == ".log") LOCUS_RETURN_IF_ERROR(ReadLog(path, &builder, &contents));
    if (path.extension() == ".sst") LOCUS_RETURN_IF_ERROR(ReadTable(path, &builder, &contents));
  }
  return contents;
}

absl::StatusOr<core::PreprocessedFrame> LoadFoundRecord(const FrameKey& key,
                                                        const FoundRecord& record) {
  if (record.log_bytes != nullptr) return DecodeFrameRecord(*record.log_bytes, key);
  LOCUS_ASSIGN_OR_RETURN(const std::string bytes,
                         ReadFileRegion(record.file, record.offset, record.bytes));
  return DecodeFrameRecord(bytes, key);
}

}  // namespace locus::storage::internal
