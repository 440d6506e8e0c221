#include "program/logging.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <mutex>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "spdlog/pattern_formatter.h"
#include "spdlog/sinks/stdout_sinks.h"
#include "spdlog/spdlog.h"

namespace locus::program {

bool AbslParseFlag(absl::string_view text, LogFormat* format, std::string* error) {
  const std::string name = absl::AsciiStrToLower(text);
  if (name == "text") {
    *format = LogFormat::kText;
  } else if (name == "json") {
    *format = LogFormat::kJson;
  } else {
    *error = "expected text or json";
    return false;
  }
  return true;
}

std::string AbslUnparseFlag(LogFormat format) {
  return format == LogFormat::kJson ? "json" : "text";
}

bool AbslParseFlag(absl::string_view text, LogLevel* level, std::string* error) {
  const std::string name = absl::AsciiStrToLower(text);
  if (name == "debug") {
    *level = LogLevel::kDebug;
  } else if (name == "info") {
    *level = LogLevel::kInfo;
  } else if (name == "warning") {
    *level = LogLevel::kWarning;
  } else if (name == "error") {
    *level = LogLevel::kError;
  } else {
    *error = "expected debug, info, warning or error";
    return false;
  }
  return true;
}

std::string AbslUnparseFlag(LogLevel level) {
  switch (level) {
    case LogLevel::kDebug:
      return "debug";
    case LogLevel::kInfo:
      return "info";
    case LogLevel::kWarning:
      return "warning";
    case LogLevel::kError:
      return "error";
  }
  return "info";
}

}  // namespace locus::program

ABSL_FLAG(locus::program::LogFormat, log_format, locus::program::LogFormat::kText,
          "log lines on stderr: text (for people) or json (one JSON object a line, for machines)");
ABSL_FLAG(locus::program::LogLevel, log_level, locus::program::LogLevel::kInfo,
          "least level logged: debug | info | warning | error");

namespace locus::program {
namespace {

std::atomic<LogFormat> g_format{LogFormat::kText};

// The logger Log writes to. gRPC's threads log until the process is gone,
// also while exit() runs static destructors, spdlog's registry (the default
// logger's owner) among them; so every logger InitLogging makes is kept
// here for good, and Log never reads the registry.
std::atomic<spdlog::logger*> g_logger{nullptr};

void KeepForever(std::shared_ptr<spdlog::logger> logger) {
  static auto* const kept = new std::vector<std::shared_ptr<spdlog::logger>>;
  static auto* const kept_mutex = new std::mutex;
  std::lock_guard<std::mutex> lock(*kept_mutex);
  g_logger.store(logger.get());
  kept->push_back(std::move(logger));
}

spdlog::logger* CurrentLogger() {
  spdlog::logger* logger = g_logger.load();
  return logger != nullptr ? logger : spdlog::default_logger_raw();
}

spdlog::level::level_enum SpdlogLevel(LogLevel level) {
  switch (level) {
    case LogLevel::kDebug:
      return spdlog::level::debug;
    case LogLevel::kInfo:
      return spdlog::level::info;
    case LogLevel::kWarning:
      return spdlog::level::warn;
    case LogLevel::kError:
      return spdlog::level::err;
  }
  return spdlog::level::info;
}

void AppendJsonString(absl::string_view text, std::string* out) {
  out->push_back('"');
  for (const char c : text) {
    switch (c) {
      case '"':
        out->append("\\\"");
        break;
      case '\\':
        out->append("\\\\");
        break;
      case '\n':
        out->append("\\n");
        break;
      case '\r':
        out->append("\\r");
        break;
      case '\t':
        out->append("\\t");
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          absl::StrAppendFormat(out, "\\u%04x", static_cast<unsigned char>(c));
        } else {
          out->push_back(c);
        }
    }
  }
  out->push_back('"');
}

// Text values are quoted (JSON-style) when they hold a space, a quote, '='
// or a control character, so that a line splits back into its fields.
void AppendTextString(absl::string_view text, std::string* out) {
  const bool plain = !text.empty() && std::none_of(text.begin(), text.end(), [](char c) {
    return c == ' ' || c == '"' || c == '=' || static_cast<unsigned char>(c) < 0x20;
  });
  if (plain) {
    out->append(text.data(), text.size());
  } else {
    AppendJsonString(text, out);
  }
}

void AppendValue(LogFormat format, const LogValue& value, std::string* out) {
  std::visit(
      [&](const auto& v) {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, absl::string_view>) {
          format == LogFormat::kJson ? AppendJsonString(v, out) : AppendTextString(v, out);
        } else if constexpr (std::is_same_v<T, bool>) {
          out->append(v ? "true" : "false");
        } else if constexpr (std::is_same_v<T, double>) {
          if (std::isfinite(v)) {
            absl::StrAppendFormat(out, "%.6g", v);
          } else {
            out->append(format == LogFormat::kJson ? "null" : absl::StrCat(v));
          }
        } else {
          absl::StrAppend(out, v);
        }
      },
      value.value());
}

}  // namespace

std::string FormatLogEvent(LogFormat format, absl::string_view event,
                           std::initializer_list<LogField> fields) {
  std::string out;
  if (format == LogFormat::kJson) {
    out.append("\"event\":");
    AppendJsonString(event, &out);
    for (const LogField& field : fields) {
      out.push_back(',');
      AppendJsonString(field.key, &out);
      out.push_back(':');
      AppendValue(format, field.value, &out);
    }
  } else {
    out.append(event.data(), event.size());
    for (const LogField& field : fields) {
      absl::StrAppend(&out, " ", field.key, "=");
      AppendValue(format, field.value, &out);
    }
  }
  return out;
}

bool LogEnabled(LogLevel level) { return CurrentLogger()->should_log(SpdlogLevel(level)); }

void Log(LogLevel level, absl::string_view event, std::initializer_list<LogField> fields) {
  spdlog::logger* logger = CurrentLogger();
  const spdlog::level::level_enum spd_level = SpdlogLevel(level);
  if (!logger->should_log(spd_level)) return;
  logger->log(spd_level, "{}", FormatLogEvent(g_format.load(), event, fields));
}

void InitLogging(absl::string_view program_name, LogFormat format, LogLevel level) {
  auto logger = std::make_shared<spdlog::logger>(std::string(program_name),
                                                 std::make_shared<spdlog::sinks::stderr_sink_mt>());
  // UTC with microseconds; the event's part (%v) is already text or JSON
  // members.
  const std::string pattern =
      format == LogFormat::kJson
          ? R"({"time":"%Y-%m-%dT%H:%M:%S.%fZ","level":"%l","program":"%n",%v})"
          : "%Y-%m-%dT%H:%M:%S.%fZ %l %n: %v";
  logger->set_formatter(
      std::make_unique<spdlog::pattern_formatter>(pattern, spdlog::pattern_time_type::utc));
  logger->set_level(SpdlogLevel(level));
  logger->flush_on(spdlog::level::trace);
  g_format.store(format);
  spdlog::set_default_logger(logger);
  KeepForever(std::move(logger));
}

void InitLoggingFromFlags(absl::string_view program_name) {
  InitLogging(program_name, absl::GetFlag(FLAGS_log_format), absl::GetFlag(FLAGS_log_level));
}

}  // namespace locus::program
