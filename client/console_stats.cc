#include "client/console_stats.h"

#include <cmath>
#include <cstdint>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/time.h"
#include "client/json_string.h"
#include "google/protobuf/descriptor.h"
#include "google/protobuf/message.h"

namespace locus::client {
namespace {

constexpr double kBytesPerMiB = 1024.0 * 1024.0;
constexpr char kRowFormat[] = "%-28s %s\n";

}  // namespace

std::string FormatStatsTable(const v1::Stats& before, const v1::Stats& after, double seconds) {
  using Counter = uint64_t (v1::Stats::*)() const;
  const std::pair<const char*, Counter> rows[] = {
      {"images acquired", &v1::Stats::images_acquired},
      {"subimages transferred", &v1::Stats::subimages_transferred},
      {"maps built", &v1::Stats::maps_built},
      {"points computed", &v1::Stats::points_computed},
      {"bytes saved by subimaging", &v1::Stats::bytes_saved_by_subimaging},
      {"frames stored", &v1::Stats::frames_stored},
      {"frames refused", &v1::Stats::frames_refused},
      {"maps shed", &v1::Stats::maps_shed},
      {"frames shed", &v1::Stats::frames_shed},
  };
  const bool rates = seconds > 0.0;
  std::string table = absl::StrFormat("%-28s %16s", "counter", "value");
  if (rates) absl::StrAppendFormat(&table, " %14s", absl::StrFormat("per s (%.1f s)", seconds));
  table += "\n";
  for (const auto& [name, counter] : rows) {
    const uint64_t now = (after.*counter)();
    const uint64_t then = (before.*counter)();
    absl::StrAppendFormat(&table, "%-28s %16d", name, now);
    if (rates && now >= then) {
      absl::StrAppendFormat(&table, " %14.1f", static_cast<double>(now - then) / seconds);
    } else if (rates) {
      absl::StrAppendFormat(&table, " %14s", "-");
    }
    table += "\n";
  }
  return table;
}

std::string FormatServerState(const v1::Stats& stats) {
  const uint64_t lookups = stats.cache_hits() + stats.cache_misses();
  const std::string hit_ratio =
      lookups == 0 ? "no lookups yet"
                   : absl::StrFormat("%.1f%% hits",
                                     100.0 * static_cast<double>(stats.cache_hits()) / lookups);
  std::string text;
  absl::StrAppendFormat(&text, kRowFormat, "server version", stats.server_version());
  absl::StrAppendFormat(
      &text, kRowFormat, "uptime",
      absl::FormatDuration(absl::Trunc(absl::Seconds(stats.uptime_s()), absl::Milliseconds(1))));
  absl::StrAppendFormat(&text, kRowFormat, "frames held", absl::StrCat(stats.frames_held()));
  absl::StrAppendFormat(
      &text, kRowFormat, "frame cache",
      absl::StrFormat("%.1f of %.1f MiB, %d frames; %d hits, %d misses (%s)",
                      static_cast<double>(stats.cache_bytes()) / kBytesPerMiB,
                      static_cast<double>(stats.cache_budget_bytes()) / kBytesPerMiB,
                      stats.cache_frames(), stats.cache_hits(), stats.cache_misses(), hit_ratio));
  absl::StrAppendFormat(
      &text, kRowFormat, "map queue",
      absl::StrFormat("%d waiting of %d, %d running, %d shed", stats.map_queue_depth(),
                      stats.map_queue_capacity(), stats.maps_running(), stats.maps_shed()));
  absl::StrAppendFormat(&text, kRowFormat, "ingest queue",
                        absl::StrFormat("%d waiting of %d, %d shed", stats.ingest_queue_depth(),
                                        stats.ingest_queue_capacity(), stats.frames_shed()));
  return text;
}

std::string StatsToJson(const v1::Stats& stats) {
  // By reflection, so that a field added to Stats is written without a
  // change here.
  using google::protobuf::FieldDescriptor;
  const google::protobuf::Descriptor* descriptor = stats.GetDescriptor();
  const google::protobuf::Reflection* reflection = stats.GetReflection();
  std::string json = "{";
  for (int i = 0; i < descriptor->field_count(); ++i) {
    const FieldDescriptor* field = descriptor->field(i);
    if (i > 0) json += ",";
    absl::StrAppend(&json, JsonString(field->name()), ":");
    switch (field->cpp_type()) {
      case FieldDescriptor::CPPTYPE_UINT64:
        absl::StrAppend(&json, reflection->GetUInt64(stats, field));
        break;
      case FieldDescriptor::CPPTYPE_UINT32:
        absl::StrAppend(&json, reflection->GetUInt32(stats, field));
        break;
      case FieldDescriptor::CPPTYPE_INT64:
        absl::StrAppend(&json, reflection->GetInt64(stats, field));
        break;
      case FieldDescriptor::CPPTYPE_INT32:
        absl::StrAppend(&json, reflection->GetInt32(stats, field));
        break;
      case FieldDescriptor::CPPTYPE_DOUBLE: {
        const double value = reflection->GetDouble(stats, field);
        if (std::isfinite(value)) {
          absl::StrAppendFormat(&json, "%.17g", value);
        } else {
          absl::StrAppend(&json, "null");
        }
        break;
      }
      case FieldDescriptor::CPPTYPE_BOOL:
        absl::StrAppend(&json, reflection->GetBool(stats, field) ? "true" : "false");
        break;
      case FieldDescriptor::CPPTYPE_STRING:
        absl::StrAppend(&json, JsonString(reflection->GetString(stats, field)));
        break;
      default:
        // Stats holds numbers and text; nothing else has a JSON form here.
        absl::StrAppend(&json, "null");
    }
  }
  json += "}";
  return json;
}

}  // namespace locus::client
