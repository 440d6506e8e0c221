// locus-store: checks and salvages a RocksDB frame store, and moves frames
// between it and the PostgreSQL database (storage/README.md).
//
//   locus-store verify DIR   every index entry and record, and whether it opens
//   locus-store repair DIR   rebuild from every readable frame; the damaged
//                            files move to DIR.damaged-YYYYMMDDTHHMMSSZ
//   locus-store export DIR URI   every frame of the RocksDB store into the database
//   locus-store import URI DIR   every frame of the database into the RocksDB store
//
// Exit codes: 0 healthy (verify) or repaired / nothing to repair (repair) or
// every frame copied or already there (export, import); 1 damaged (verify),
// the check or repair failed, or a frame was not copied; 2 bad usage. Stop
// the server using the RocksDB store first.

#include <iostream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "program/command_line.h"
#include "program/logging.h"
#include "storage/store_salvage.h"
#include "storage/store_spec.h"
#include "storage/store_transfer.h"

namespace {

using locus::program::kExitOk;
constexpr int kExitDamagedOrFailed = locus::program::kExitFailure;

const locus::program::ProgramInfo& Info() {
  static const locus::program::ProgramInfo info{
      .name = "locus-store",
      .usage =
          "locus-store verify DIR | locus-store repair DIR |\n"
          "       locus-store export DIR URI | locus-store import URI DIR\n"
          "  verify: checks every index entry and record of the RocksDB store in DIR and\n"
          "          whether it opens; exit 0 only when all is well\n"
          "  repair: rebuilds DIR from every readable frame, listing the frames lost; the\n"
          "          damaged files are moved to DIR.damaged-<UTC time>\n"
          "  export: copies every frame of the RocksDB store in DIR into the PostgreSQL\n"
          "          database URI (libpq's, optionally led by postgres:), checking each\n"
          "          record; frames already there are counted, not copied again\n"
          "  import: the same from the database URI into the RocksDB store in DIR\n"
          "  export, import: exit 0 only when no frame failed",
      .flag_sources = {"storage/locus_store_main.cc"}};
  return info;
}

int Usage() {
  return locus::program::PrintUsageError(
      Info(), "expected verify DIR, repair DIR, export DIR URI or import URI DIR");
}

int Verify(const std::string& dir) {
  const absl::StatusOr<locus::storage::StoreCheck> check = locus::storage::VerifyRocksDbStore(dir);
  if (!check.ok()) {
    locus::program::LogFailure(absl::StrCat("verify ", dir), check.status());
    return kExitDamagedOrFailed;
  }
  std::cout << locus::storage::FormatStoreCheck(*check);
  return check->healthy() ? kExitOk : kExitDamagedOrFailed;
}

int Repair(const std::string& dir) {
  const absl::StatusOr<locus::storage::StoreRepair> repair =
      locus::storage::RepairRocksDbStore(dir);
  if (!repair.ok()) {
    locus::program::LogFailure(absl::StrCat("repair ", dir), repair.status());
    return kExitDamagedOrFailed;
  }
  std::cout << locus::storage::FormatStoreRepair(*repair);
  return kExitOk;
}

// The database's --store value: URI as given after "postgres:", or led by it.
std::string PostgresSpec(const std::string& uri) {
  return uri.starts_with("postgres:") && !uri.starts_with("postgres://")
             ? uri
             : absl::StrCat("postgres:", uri);
}

// Logs each failed frame as it happens and the counts at most once a second
// and at the end: a long copy shows it is moving.
class ProgressLog {
 public:
  explicit ProgressLog(std::string command) : command_(std::move(command)) {}
  void operator()(const locus::storage::StoreTransfer& so_far) {
    using locus::program::LogLevel;
    if (so_far.failed.size() > failed_logged_) {
      const locus::storage::FrameProblem& problem = so_far.failed.back();
      locus::program::Log(LogLevel::kWarning, "frame_not_copied",
                          {{"source_id", problem.key.source_id},
                           {"frame_id", problem.key.frame_id},
                           {"why", problem.problem}});
      failed_logged_ = so_far.failed.size();
    }
    const uint64_t done = so_far.copied + so_far.already_present + so_far.failed.size();
    if (done != so_far.listed && absl::Now() - last_ < absl::Seconds(1)) return;
    last_ = absl::Now();
    locus::program::Log(LogLevel::kInfo, "progress",
                        {{"command", command_},
                         {"frames_done", done},
                         {"frames", so_far.listed},
                         {"copied", so_far.copied},
                         {"already_present", so_far.already_present},
                         {"failed", static_cast<uint64_t>(so_far.failed.size())}});
  }

 private:
  std::string command_;
  std::size_t failed_logged_ = 0;
  absl::Time last_ = absl::Now();
};

// export/import: the copy's summary on stdout; exit 0 only when no frame failed.
int Copy(const std::string& command, const std::string& from_spec, const std::string& to_spec) {
  ProgressLog progress(command);
  const absl::StatusOr<locus::storage::StoreTransfer> transfer = locus::storage::CopyStore(
      from_spec, to_spec, [&](const locus::storage::StoreTransfer& so_far) { progress(so_far); });
  const std::string what = absl::StrCat(command, " ", locus::storage::StoreDisplayName(from_spec),
                                        " -> ", locus::storage::StoreDisplayName(to_spec));
  if (!transfer.ok()) {
    locus::program::LogFailure(what, transfer.status());
    return kExitDamagedOrFailed;
  }
  std::cout << what << ": " << locus::storage::FormatStoreTransfer(*transfer);
  return transfer->ok() ? kExitOk : kExitDamagedOrFailed;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args = locus::program::ParseProgramCommandLine(argc, argv, Info());
  if (args.empty()) return Usage();
  const std::string_view command = args[0];
  if (command == "verify" && args.size() == 2) return Verify(args[1]);
  if (command == "repair" && args.size() == 2) return Repair(args[1]);
  if (command == "export" && args.size() == 3) {
    return Copy(args[0], "rocksdb:" + args[1], PostgresSpec(args[2]));
  }
  if (command == "import" && args.size() == 3) {
    return Copy(args[0], PostgresSpec(args[1]), "rocksdb:" + args[2]);
  }
  return Usage();
}
