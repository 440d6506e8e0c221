#include "storage/internal/wal_scan.h"

#include <algorithm>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/status_macros.h"
#include "rocksdb/slice.h"
#include "rocksdb/status.h"
#include "rocksdb/write_batch.h"
#include "storage/internal/byte_reading.h"
#include "storage/internal/record_format.h"

namespace locus::storage::internal {
namespace {

constexpr std::size_t kBlockBytes = 32768;
constexpr std::size_t kHeaderBytes = 7;
constexpr std::size_t kRecyclableHeaderBytes = 11;
constexpr std::size_t kBatchHeaderBytes = 12;  // sequence u64, count u32

enum FragmentType : uint8_t {
  kZero = 0,
  kFull = 1,
  kFirst = 2,
  kMiddle = 3,
  kLast = 4,
  kRecyclableFull = 5,
  kRecyclableFirst = 6,
  kRecyclableLast = 8,
  kSetCompression = 9,
};

// RocksDB stores crc32c values masked (crc32c.h), so that a checksum of
// data holding checksums stays well distributed.
uint32_t UnmaskCrc(uint32_t masked) {
  const uint32_t rotated = masked - 0xa282ead8u;
  return (rotated >> 17) | (rotated << 15);
}

// Hands each key of an intact write to the visitor.
class BatchVisitor final : public rocksdb::WriteBatch::Handler {
 public:
  BatchVisitor(uint64_t sequence, const std::function<void(const WalWrite&)>& visit)
      : sequence_(sequence), visit_(visit) {}

  rocksdb::Status PutCF(uint32_t column_family, const rocksdb::Slice& key,
                        const rocksdb::Slice& value) override {
    Visit(column_family, false, key, value);
    return rocksdb::Status::OK();
  }
  rocksdb::Status DeleteCF(uint32_t column_family, const rocksdb::Slice& key) override {
    Visit(column_family, true, key, rocksdb::Slice());
    return rocksdb::Status::OK();
  }
  rocksdb::Status SingleDeleteCF(uint32_t column_family, const rocksdb::Slice& key) override {
    return DeleteCF(column_family, key);
  }

 private:
  void Visit(uint32_t column_family, bool is_delete, const rocksdb::Slice& key,
             const rocksdb::Slice& value) {
    visit_(WalWrite{sequence_++, column_family, is_delete, std::string_view(key.data(), key.size()),
                    std::string_view(value.data(), value.size())});
  }

  uint64_t sequence_;
  const std::function<void(const WalWrite&)>& visit_;
};

// The first key of a write from its first bytes, or "" when they are too
// short or not a put (tag, optional column family varint, key varstring).
std::string FirstKeyOf(std::string_view batch) {
  if (batch.size() <= kBatchHeaderBytes) return "";
  ByteReader reader(batch.substr(kBatchHeaderBytes));
  const std::optional<uint8_t> tag = reader.Byte();
  constexpr uint8_t kTypeValue = 0x1, kTypeColumnFamilyValue = 0x5;
  if (!tag.has_value() || (*tag != kTypeValue && *tag != kTypeColumnFamilyValue)) return "";
  if (*tag == kTypeColumnFamilyValue && !reader.Varint().has_value()) return "";
  const std::optional<uint64_t> key_bytes = reader.Varint();
  if (!key_bytes.has_value()) return "";
  const std::optional<std::string_view> key = reader.Bytes(*key_bytes);
  return key.has_value() ? std::string(*key) : "";
}

// Follows fragments, assembling writes and noting damage.
class WalScanner {
 public:
  WalScanner(std::string_view log, const std::function<void(const WalWrite&)>& visit)
      : log_(log), visit_(visit) {}

  absl::StatusOr<WalScan> Scan() {
    std::size_t pos = 0;
    while (pos < log_.size()) {
      const std::size_t block_end = (pos / kBlockBytes + 1) * kBlockBytes;
      if (block_end - pos < kHeaderBytes) {  // zero padding
        pos = block_end;
        continue;
      }
      if (log_.size() - pos < kHeaderBytes) {
        EndTorn(pos, "the file ends inside a fragment header");
        return std::move(scan_);
      }
      const uint32_t masked_crc = LoadLe32(log_.data() + pos);
      const std::size_t length = static_cast<uint8_t>(log_[pos + 4]) |
                                 (std::size_t{static_cast<uint8_t>(log_[pos + 5])} << 8);
      const uint8_t type = static_cast<uint8_t>(log_[pos + 6]);
      if (type == kZero && length == 0) {  // preallocated, never written
        pos = block_end;
        continue;
      }
      const std::size_t header_bytes = type >= kRecyclableFull && type <= kRecyclableLast
                                           ? kRecyclableHeaderBytes
                                           : kHeaderBytes;
      const std::size_t end = pos + header_bytes + length;
      if (end > log_.size() && block_end >= log_.size()) {
        EndTorn(pos, "the file ends inside a fragment");
        return std::move(scan_);
      }
      if (end > block_end) {
        Damage(pos, block_end - pos, "a fragment length past its block");
        pos = block_end;
        continue;
      }
      const std::string_view checked = log_.substr(pos + 6, end - pos - 6);
      if (UnmaskCrc(masked_crc) != Crc32c(checked)) {
        const bool starts_write =
            type == kFull || type == kFirst || type == kRecyclableFull || type == kRecyclableFirst;
        Damage(pos, end - pos, "checksum mismatch",
               starts_write ? log_.substr(pos + header_bytes, length) : std::string_view());
        pos = end;
        continue;
      }
      const std::string_view payload = log_.substr(pos + header_bytes, length);
      LOCUS_RETURN_IF_ERROR(Fragment(pos, end, type, payload));
      pos = end;
    }
    if (write_start_.has_value()) EndTorn(*write_start_, "the file ends inside a write");
    return std::move(scan_);
  }

 private:
  absl::Status Fragment(std::size_t pos, std::size_t end, uint8_t type, std::string_view payload) {
    const uint8_t kind = type >= kRecyclableFull && type <= kRecyclableLast
                             ? static_cast<uint8_t>(type - kRecyclableFull + kFull)
                             : type;
    switch (kind) {
      case kFull:
        AbandonWrite(pos);
        Write(pos, end, payload);
        return absl::OkStatus();
      case kFirst:
        AbandonWrite(pos);
        write_start_ = pos;
        write_.assign(payload.data(), payload.size());
        return absl::OkStatus();
      case kMiddle:
      case kLast:
        if (!write_start_.has_value()) {
          Damage(pos, end - pos, "the rest of a write whose start is lost");
          return absl::OkStatus();
        }
        write_.append(payload.data(), payload.size());
        if (kind == kLast) {
          const std::size_t start = *write_start_;
          write_start_.reset();
          Write(start, end, write_);
        }
        return absl::OkStatus();
      case kSetCompression:
        if (!payload.empty() && payload[0] != 0) {
          return absl::UnimplementedError("a compressed write-ahead log");
        }
        return absl::OkStatus();
      default:
        Damage(pos, end - pos, absl::StrCat("unknown fragment type ", type));
        return absl::OkStatus();
    }
  }

  // A write whose FIRST fragment was followed by another write's start.
  void AbandonWrite(std::size_t pos) {
    if (!write_start_.has_value()) return;
    Damage(*write_start_, pos - *write_start_, "a write missing its end");
    write_start_.reset();
  }

  void Write(std::size_t start, std::size_t end, std::string_view batch) {
    if (batch.size() < kBatchHeaderBytes) {
      Damage(start, end - start, "a write shorter than its header");
      return;
    }
    BatchVisitor visitor(LoadLe64(batch.data()), visit_);
    rocksdb::WriteBatch write_batch{std::string(batch)};
    if (const rocksdb::Status status = write_batch.Iterate(&visitor); !status.ok()) {
      Damage(start, end - start, absl::StrCat("a malformed write: ", status.ToString()));
      return;
    }
    open_damage_ = false;
  }

  // Extends the damage being reported when nothing readable came between.
  // `unverified_start`: the bytes of a damaged fragment that began a write,
  // to name its key as far as they still can.
  void Damage(std::size_t offset, std::size_t bytes, std::string reason,
              std::string_view unverified_start = {}) {
    std::string key = write_start_.has_value() ? FirstKeyOf(write_) : "";
    if (write_start_.has_value()) offset = std::min(offset, *write_start_);
    write_start_.reset();
    const bool unverified = key.empty() && !unverified_start.empty();
    if (unverified) key = FirstKeyOf(unverified_start);
    if (!open_damage_ || scan_.damage.empty()) {
      scan_.damage.push_back(WalDamage{offset, 0, std::move(reason), {}, false});
      open_damage_ = true;
    }
    WalDamage& damage = scan_.damage.back();
    damage.bytes = offset + bytes - damage.offset;
    if (!key.empty()) {
      damage.keys.push_back(std::move(key));
      damage.keys_unverified = damage.keys_unverified || unverified;
    }
  }

  void EndTorn(std::size_t offset, std::string reason) {
    if (write_start_.has_value()) offset = *write_start_;
    WalDamage torn{offset, log_.size() - offset, std::move(reason), {}, false};
    if (std::string key = write_start_.has_value() ? FirstKeyOf(write_) : ""; !key.empty()) {
      torn.keys.push_back(std::move(key));
    }
    write_start_.reset();
    scan_.torn_tail = std::move(torn);
  }

  const std::string_view log_;
  const std::function<void(const WalWrite&)>& visit_;
  WalScan scan_;
  std::optional<std::size_t> write_start_;  // of the write being assembled
  std::string write_;
  bool open_damage_ = false;
};

}  // namespace

absl::StatusOr<WalScan> ScanWal(const std::string& path,
                                const std::function<void(const WalWrite&)>& visit) {
  LOCUS_ASSIGN_OR_RETURN(const std::string log, ReadWholeFile(path));
  return WalScanner(log, visit).Scan();
}

std::string DescribeWalDamage(const WalDamage& damage) {
  std::string text =
      absl::StrCat("offset ", damage.offset, ", ", damage.bytes, " bytes: ", damage.reason);
  if (!damage.keys.empty()) {
    std::vector<std::string> names;
    for (const std::string& key : damage.keys) names.push_back(DescribeStoredKey(key));
    absl::StrAppend(&text, " (starting ", absl::StrJoin(names, ", "),
                    damage.keys_unverified ? ", as far as the damaged bytes tell" : "", ")");
  }
  return text;
}

}  // namespace locus::storage::internal
