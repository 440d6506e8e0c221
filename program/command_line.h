#ifndef LOCUS_PROGRAM_COMMAND_LINE_H_
#define LOCUS_PROGRAM_COMMAND_LINE_H_

// The command line of every Locus program, on Abseil flags.

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace locus::program {

// Exit codes of the programs.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;  // an RPC, an I/O or the start failed
inline constexpr int kExitUsage = 2;    // bad flags or arguments

// A command line made ready for absl::ParseCommandLine.
//
// * Abseil flag names cannot hold '-', so "--max-images=3" is rewritten as
//   "--max_images=3": both spellings work (in a --flagfile, '_' only).
// * absl::ParseCommandLine exits with status 1 on an undefined flag or a
//   value that does not parse, and the programs reserve 1 for failures.
//   Prepare checks first that every flag before "--" (and in every
//   --flagfile) is defined and that its value parses, and answers
//   INVALID_ARGUMENT naming the flag otherwise.
class CommandLine {
 public:
  static absl::StatusOr<CommandLine> Prepare(int argc, char** argv);

  int argc() const { return static_cast<int>(args_.size()); }
  // Valid while this object lives and is not modified.
  char** argv();

 private:
  std::vector<std::string> args_;
  std::vector<char*> pointers_;
};

// What ParseProgramCommandLine says about a program.
struct ProgramInfo {
  absl::string_view name;  // "locus-server"
  // The usage line(s) after "Usage: ", e.g. "locus-server [--flag=value]...".
  std::string usage;
  // Source files (path suffixes, "client/main_console.cc") whose flags
  // --help lists; the flags of program/ (--log_format, ...) always.
  std::vector<absl::string_view> flag_sources;
};

// Parses the command line with Abseil flags and sets up logging
// (--log_format, --log_level). Answers the usage flags itself:
//   --help      "Usage: <usage>" and the program's flags on stdout, exit 0
//   --helpfull  the same with every flag linked in, exit 0
//   --version   VersionLine(name) on stdout, exit 0
// A flag that is unknown or does not parse: "NAME: --flag: why" and the
// usage on stderr, exit kExitUsage. --flagfile=FILE reads flags from FILE,
// one "--name=value" a line (Abseil's format). Returns the positional
// arguments, without argv[0].
std::vector<std::string> ParseProgramCommandLine(int argc, char** argv, const ProgramInfo& info);

// Prints "NAME: message", the usage line and a hint to --help on stderr;
// returns kExitUsage. With --log_format=json it is one log event instead,
// "usage_error" (message, usage), so that stderr stays JSON.
int PrintUsageError(const ProgramInfo& info, absl::string_view message);

// Logs the error event "failed": what failed (`what`, e.g. "map request
// to 127.0.0.1:50051") and `status` ("CODE: message"); returns
// kExitFailure.
int LogFailure(absl::string_view what, const absl::Status& status);

}  // namespace locus::program

#endif  // LOCUS_PROGRAM_COMMAND_LINE_H_
