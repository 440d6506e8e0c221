#ifndef LOCUS_CLIENT_CONSOLE_STATS_H_
#define LOCUS_CLIENT_CONSOLE_STATS_H_

// The server's counters (the paper's Table 1) as a table for people.

#include <string>

#include "locus/v1/terrain_map_service.pb.h"

namespace locus::client {

// One line per counter: its name, its value in `after` and its rate
// between the two samples, `seconds` apart (no rate column when seconds is
// not > 0). A counter that went down (a restarted server) shows no rate.
std::string FormatStatsTable(const v1::Stats& before, const v1::Stats& after, double seconds);

}  // namespace locus::client

#endif  // LOCUS_CLIENT_CONSOLE_STATS_H_
