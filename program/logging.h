#ifndef LOCUS_PROGRAM_LOGGING_H_
#define LOCUS_PROGRAM_LOGGING_H_

// The programs' log: one line per event on stderr through spdlog, as text
// for people or as one JSON object a line for machines (--log_format=json),
// at or above --log_level. An event is a short name and key/value fields:
//
//   program::Log(LogLevel::kInfo, "rpc", {{"request_id", id}, {"method", method},
//                                         {"code", "OK"}, {"ms", 2.1}});
//
// text: 2026-12-22T11:30:14.123456Z info locus-server: rpc request_id=... method=... code=OK ms=2.1
// json: {"time":"2026-12-22T11:30:14.123456Z","level":"info","program":"locus-server",
//        "event":"rpc","request_id":"...","method":"...","code":"OK","ms":2.1}
//
// Never put a secret (a token, a key) or a frame's pixels into a field.
// Thread-safe.

#include <cstdint>
#include <initializer_list>
#include <string>
#include <type_traits>
#include <variant>

#include "absl/strings/string_view.h"

namespace locus::program {

enum class LogLevel { kDebug, kInfo, kWarning, kError };
enum class LogFormat { kText, kJson };

// The value of one field: text, an integer, a real number or a boolean. It
// views the text it is made from: use it within the Log call.
class LogValue {
 public:
  using Variant = std::variant<absl::string_view, int64_t, uint64_t, double, bool>;
  LogValue(absl::string_view text) : value_(text) {}               // NOLINT: implicit by design
  LogValue(const char* text) : value_(absl::string_view(text)) {}  // NOLINT
  LogValue(const std::string& text) : value_(absl::string_view(text)) {}  // NOLINT
  template <typename T,
            std::enable_if_t<std::is_integral_v<T> && !std::is_same_v<T, bool>, int> = 0>
  LogValue(T number)  // NOLINT
      : value_(std::is_signed_v<T> ? Variant(static_cast<int64_t>(number))
                                   : Variant(static_cast<uint64_t>(number))) {}
  LogValue(double number) : value_(number) {}  // NOLINT
  LogValue(bool flag) : value_(flag) {}        // NOLINT
  const Variant& value() const { return value_; }

 private:
  Variant value_;
};

struct LogField {
  absl::string_view key;  // [a-z0-9_]+
  LogValue value;
};

// Logs `event` with `fields` when `level` is at or above the threshold.
void Log(LogLevel level, absl::string_view event, std::initializer_list<LogField> fields = {});
bool LogEnabled(LogLevel level);

// The event's part of a line (after time, level and program): text
// `event key=value key="a value"`, or the JSON members
// `"event":"...","key":value` (strings escaped, so one event stays one line).
std::string FormatLogEvent(LogFormat format, absl::string_view event,
                           std::initializer_list<LogField> fields);

// Sends the log to stderr as `program_name` in `format` from `level` on.
// Called by ParseProgramCommandLine from --log_format and --log_level; until
// then events go out as text at info.
void InitLogging(absl::string_view program_name, LogFormat format, LogLevel level);
// From the --log_format and --log_level flags.
void InitLoggingFromFlags(absl::string_view program_name);

// The flags' spellings: text | json; debug | info | warning | error.
bool AbslParseFlag(absl::string_view text, LogFormat* format, std::string* error);
std::string AbslUnparseFlag(LogFormat format);
bool AbslParseFlag(absl::string_view text, LogLevel* level, std::string* error);
std::string AbslUnparseFlag(LogLevel level);

}  // namespace locus::program

#endif  // LOCUS_PROGRAM_LOGGING_H_
