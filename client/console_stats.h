#ifndef LOCUS_CLIENT_CONSOLE_STATS_H_
#define LOCUS_CLIENT_CONSOLE_STATS_H_

// What GetStats reports, for people (the paper's Table 1 as a table, then
// the server's state) and for machines (one JSON object).

#include <string>

#include "locus/v1/terrain_map_service.pb.h"

namespace locus::client {

// One line per counter (Table 1, then the maps and frames shed): its name,
// its value in `after` and its rate between the two samples, `seconds`
// apart (no rate column when seconds is not > 0). A counter that went down
// (a restarted server) shows no rate.
std::string FormatStatsTable(const v1::Stats& before, const v1::Stats& after, double seconds);

// The server's state now, one line each: version, uptime, frames held, the
// frame cache (MiB held of its budget, frames, hits, misses, hit ratio),
// the map queue (waiting of its capacity, running, shed) and the ingest
// queue (waiting of its capacity, shed).
std::string FormatServerState(const v1::Stats& stats);

// Every field of `stats` under its proto name, numbers as JSON numbers, on
// one line: {"images_acquired":16,...,"server_version":"0.1.0 (git ...)",...}.
std::string StatsToJson(const v1::Stats& stats);

}  // namespace locus::client

#endif  // LOCUS_CLIENT_CONSOLE_STATS_H_
