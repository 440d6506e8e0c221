#include "program/command_line.h"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>

#include "absl/flags/commandlineflag.h"
#include "absl/flags/declare.h"
#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/reflection.h"
#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/string_view.h"
#include "program/logging.h"
#include "program/version.h"

ABSL_DECLARE_FLAG(locus::program::LogFormat, log_format);

namespace locus::program {
namespace {

// Nested --flagfile deeper than this is taken for a loop.
constexpr int kMaxFlagfileDepth = 8;

// Abseil's usage flags; ParseProgramCommandLine answers them before
// absl::ParseCommandLine sees the line.
bool IsUsageFlag(absl::string_view name) {
  return name == "help" || name == "helpfull" || name == "helpshort" || name == "helppackage" ||
         name == "helpon" || name == "helpmatch" || name == "version" || name == "only_check_args";
}

absl::Status CheckFlagfiles(absl::string_view files, int depth);

// `typed` as written (for messages), `name` with '_' for '-'.
absl::Status CheckFlag(const std::string& typed, const std::string& name, bool has_value,
                       const std::string& value, int depth) {
  if (IsUsageFlag(name)) return absl::OkStatus();
  absl::CommandLineFlag* flag = absl::FindCommandLineFlag(name);
  if (flag == nullptr) {
    // --nofoo negates a boolean --foo.
    if (absl::StartsWith(name, "no") && !has_value) {
      absl::CommandLineFlag* negated = absl::FindCommandLineFlag(name.substr(2));
      if (negated != nullptr && negated->IsOfType<bool>()) return absl::OkStatus();
    }
    return absl::InvalidArgumentError(absl::StrCat("--", typed, ": unknown flag"));
  }
  if (flag->IsOfType<bool>() && !has_value) return absl::OkStatus();
  if (!has_value) return absl::InvalidArgumentError(absl::StrCat("--", typed, ": missing value"));
  if (name == "flagfile") return CheckFlagfiles(value, depth + 1);
  // Parsing sets the flag; absl::ParseCommandLine sets it again.
  std::string error;
  if (!flag->ParseFrom(value, &error)) {
    return absl::InvalidArgumentError(
        absl::StrCat("--", typed, ": bad value \"", value, "\": ", error));
  }
  return absl::OkStatus();
}

// Splits "--name=value" / "-name": false when `arg` is no flag.
bool SplitFlag(std::string& arg, std::string* typed, std::string* name, bool* has_value,
               std::string* value) {
  // A flag starts with '-' or "--" and then a letter; "-1,2" is a value.
  const std::size_t dashes = absl::StartsWith(arg, "--") ? 2 : (absl::StartsWith(arg, "-") ? 1 : 0);
  if (dashes == 0 || arg.size() <= dashes ||
      !absl::ascii_isalpha(static_cast<unsigned char>(arg[dashes]))) {
    return false;
  }
  const std::size_t equals = arg.find('=');
  const std::size_t name_end = equals == std::string::npos ? arg.size() : equals;
  *typed = arg.substr(dashes, name_end - dashes);
  std::replace(arg.begin() + dashes, arg.begin() + name_end, '-', '_');
  *name = arg.substr(dashes, name_end - dashes);
  *has_value = equals != std::string::npos;
  *value = *has_value ? arg.substr(equals + 1) : std::string();
  return true;
}

// Abseil's flagfile format: one flag a line, "--name=value"; blank lines and
// lines starting with '#' are skipped.
absl::Status CheckFlagfiles(absl::string_view files, int depth) {
  if (depth > kMaxFlagfileDepth) {
    return absl::InvalidArgumentError("--flagfile: nested too deep (a file that reads itself?)");
  }
  for (absl::string_view file : absl::StrSplit(files, ',', absl::SkipEmpty())) {
    std::ifstream in{std::string(file)};
    if (!in) {
      return absl::InvalidArgumentError(absl::StrCat("--flagfile: cannot read '", file, "'"));
    }
    std::string line;
    for (int number = 1; std::getline(in, line); ++number) {
      std::string arg(absl::StripAsciiWhitespace(line));
      if (arg.empty() || arg[0] == '#') continue;
      std::string typed, name, value;
      bool has_value = false;
      if (!SplitFlag(arg, &typed, &name, &has_value, &value)) {
        return absl::InvalidArgumentError(
            absl::StrCat("--flagfile: ", file, ":", number, ": expected --name=value"));
      }
      if (absl::Status checked = CheckFlag(typed, name, has_value, value, depth); !checked.ok()) {
        return absl::InvalidArgumentError(
            absl::StrCat("--flagfile: ", file, ":", number, ": ", checked.message()));
      }
    }
  }
  return absl::OkStatus();
}

bool FromProgramSources(const absl::CommandLineFlag& flag, const ProgramInfo& info) {
  const std::string file = flag.Filename();
  if (absl::StrContains(file, "program/")) return true;
  return std::any_of(info.flag_sources.begin(), info.flag_sources.end(),
                     [&](absl::string_view source) { return absl::EndsWith(file, source); });
}

void PrintHelp(const ProgramInfo& info, bool every_flag) {
  std::map<std::string, const absl::CommandLineFlag*> flags;  // sorted by name
  for (const auto& [name, flag] : absl::GetAllFlags()) {
    if (every_flag || FromProgramSources(*flag, info)) flags.emplace(std::string(name), flag);
  }
  std::cout << "Usage: " << info.usage << "\n\n"
            << "Flags (--name=value or --name value; --flagfile=FILE reads them from FILE, one a "
               "line; --helpfull lists every flag, --version the version):\n";
  for (const auto& [name, flag] : flags) {
    std::cout << "  --" << name << " (default: \"" << flag->DefaultValue() << "\")\n      "
              << flag->Help() << "\n";
  }
  std::cout << std::flush;
}

// Answers --help, --helpfull and --version, which may stand anywhere
// before "--".
void AnswerUsageFlags(int argc, char** argv, const ProgramInfo& info) {
  for (int i = 1; i < argc; ++i) {
    const absl::string_view arg = argv[i];
    if (arg == "--") return;
    if (arg == "--help" || arg == "-help" || arg == "-h" || arg == "--helpshort") {
      PrintHelp(info, /*every_flag=*/false);
      std::exit(kExitOk);
    }
    if (arg == "--helpfull" || arg == "-helpfull") {
      PrintHelp(info, /*every_flag=*/true);
      std::exit(kExitOk);
    }
    if (arg == "--version" || arg == "-version") {
      std::cout << VersionLine(info.name) << std::endl;
      std::exit(kExitOk);
    }
  }
}

}  // namespace

absl::StatusOr<CommandLine> CommandLine::Prepare(int argc, char** argv) {
  CommandLine out;
  out.args_.assign(argv, argv + argc);
  for (std::size_t i = 1; i < out.args_.size(); ++i) {
    std::string& arg = out.args_[i];
    if (arg == "--") break;
    std::string typed, name, value;
    bool has_value = false;
    if (!SplitFlag(arg, &typed, &name, &has_value, &value)) continue;  // positional
    if (!has_value && !IsUsageFlag(name)) {
      const absl::CommandLineFlag* flag = absl::FindCommandLineFlag(name);
      if (flag != nullptr && !flag->IsOfType<bool>() && i + 1 < out.args_.size()) {
        value = out.args_[++i];  // "--flag value"
        has_value = true;
      }
    }
    if (absl::Status checked = CheckFlag(typed, name, has_value, value, 0); !checked.ok()) {
      return checked;
    }
  }
  return out;
}

char** CommandLine::argv() {
  pointers_.clear();
  for (std::string& arg : args_) pointers_.push_back(arg.data());
  pointers_.push_back(nullptr);
  return pointers_.data();
}

int PrintUsageError(const ProgramInfo& info, absl::string_view message) {
  if (absl::GetFlag(FLAGS_log_format) == LogFormat::kJson) {
    // A mistake found while the command line is read comes before the log
    // is set up; --log_format=json written before it is set already.
    InitLoggingFromFlags(info.name);
    Log(LogLevel::kError, "usage_error",
        {{"message", message},
         {"usage", info.usage},
         {"help", absl::StrCat(info.name, " --help")}});
    return kExitUsage;
  }
  std::cerr << info.name << ": " << message << "\nUsage: " << info.usage << "\nRun '" << info.name
            << " --help' for the flags.\n";
  return kExitUsage;
}

int LogFailure(absl::string_view what, const absl::Status& status) {
  Log(LogLevel::kError, "failed",
      {{"what", what},
       {"status", absl::StrCat(absl::StatusCodeToString(status.code()), ": ", status.message())}});
  return kExitFailure;
}

std::vector<std::string> ParseProgramCommandLine(int argc, char** argv, const ProgramInfo& info) {
  AnswerUsageFlags(argc, argv, info);
  absl::StatusOr<CommandLine> command_line = CommandLine::Prepare(argc, argv);
  if (!command_line.ok()) std::exit(PrintUsageError(info, command_line.status().message()));
  const std::vector<char*> parsed =
      absl::ParseCommandLine(command_line->argc(), command_line->argv());
  InitLoggingFromFlags(info.name);
  return std::vector<std::string>(parsed.begin() + 1, parsed.end());
}

}  // namespace locus::program
