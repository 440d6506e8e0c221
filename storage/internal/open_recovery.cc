#include "storage/internal/open_recovery.h"

#include <algorithm>
#include <filesystem>
#include <system_error>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/string_view.h"
#include "storage/internal/wal_scan.h"
#include "storage/store_salvage.h"

namespace locus::storage::internal {

WalCheck CheckWriteAheadLogs(const std::string& dir) {
  WalCheck check;
  std::error_code error;
  std::vector<std::filesystem::path> logs;
  for (const auto& entry : std::filesystem::directory_iterator(dir, error)) {
    if (entry.path().extension() == ".log") logs.push_back(entry.path());
  }
  std::sort(logs.begin(), logs.end());
  for (const std::filesystem::path& log : logs) {
    const std::string name = log.filename().string();
    const absl::StatusOr<WalScan> scan = ScanWal(log.string(), [](const WalWrite&) {});
    if (!scan.ok()) {
      check.damage.push_back(absl::StrCat(name, ": ", scan.status().message()));
      continue;
    }
    for (const WalDamage& damage : scan->damage) {
      check.damage.push_back(absl::StrCat(name, ": ", DescribeWalDamage(damage)));
    }
    if (scan->torn_tail.has_value()) {
      check.torn_writes.push_back(absl::StrCat(name, ": ", DescribeWalDamage(*scan->torn_tail)));
    }
  }
  return check;
}

absl::Status DamagedStoreError(const std::string& dir, const WalCheck& wal,
                               const absl::Status& cause) {
  absl::string_view cause_message = cause.message();
  const std::string prefix = absl::StrCat("rocksdb:", dir, ": ");
  if (absl::StartsWith(cause_message, prefix)) cause_message.remove_prefix(prefix.size());
  const std::string what =
      wal.damage.empty()
          ? std::string(cause_message)
          : absl::StrCat("the write-ahead log is damaged where it holds acknowledged frames: ",
                         absl::StrJoin(wal.damage, "; "));
  return absl::DataLossError(
      absl::StrCat("rocksdb:", dir, ": ", what,
                   ". The store is not opened, so that no acknowledged frame is dropped "
                   "silently: ",
                   SalvageAdvice(dir)));
}

}  // namespace locus::storage::internal
