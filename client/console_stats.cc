#include "client/console_stats.h"

#include <cstdint>
#include <utility>

#include "absl/strings/str_format.h"

namespace locus::client {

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

}  // namespace locus::client
