// locus-store: checks and salvages a RocksDB frame store (storage/README.md).
//
//   locus-store verify DIR   every index entry and record, and whether it opens
//   locus-store repair DIR   rebuild from every readable frame; the damaged
//                            files move to DIR.damaged-YYYYMMDDTHHMMSSZ
//
// Exit codes: 0 healthy (verify) or repaired / nothing to repair (repair);
// 1 damaged (verify) or the check or repair failed; 2 bad usage. Stop the
// server using the store first.

#include <iostream>
#include <string>
#include <string_view>
#include <vector>

#include "absl/strings/str_cat.h"
#include "program/command_line.h"
#include "storage/store_salvage.h"

namespace {

using locus::program::kExitOk;
constexpr int kExitDamagedOrFailed = locus::program::kExitFailure;

const locus::program::ProgramInfo& Info() {
  static const locus::program::ProgramInfo info{
      .name = "locus-store",
      .usage =
          "locus-store verify DIR | locus-store repair DIR\n"
          "  verify: checks every index entry and record of the RocksDB store in DIR and\n"
          "          whether it opens; exit 0 only when all is well\n"
          "  repair: rebuilds DIR from every readable frame, listing the frames lost; the\n"
          "          damaged files are moved to DIR.damaged-<UTC time>",
      .flag_sources = {"storage/locus_store_main.cc"}};
  return info;
}

int Usage() { return locus::program::PrintUsageError(Info(), "expected a command and a DIR"); }

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args = locus::program::ParseProgramCommandLine(argc, argv, Info());
  if (args.size() != 2) return Usage();
  const std::string_view command = args[0];
  const std::string& dir = args[1];
  if (command == "verify") {
    const absl::StatusOr<locus::storage::StoreCheck> check =
        locus::storage::VerifyRocksDbStore(dir);
    if (!check.ok()) {
      locus::program::LogFailure(absl::StrCat("verify ", dir), check.status());
      return kExitDamagedOrFailed;
    }
    std::cout << locus::storage::FormatStoreCheck(*check);
    return check->healthy() ? kExitOk : kExitDamagedOrFailed;
  }
  if (command == "repair") {
    const absl::StatusOr<locus::storage::StoreRepair> repair =
        locus::storage::RepairRocksDbStore(dir);
    if (!repair.ok()) {
      locus::program::LogFailure(absl::StrCat("repair ", dir), repair.status());
      return kExitDamagedOrFailed;
    }
    std::cout << locus::storage::FormatStoreRepair(*repair);
    return kExitOk;
  }
  return Usage();
}
