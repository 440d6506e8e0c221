#ifndef LOCUS_CLIENT_MAP_JSON_H_
#define LOCUS_CLIENT_MAP_JSON_H_

// A JSON description of an elevation map for machines: its geometry, labels
// and statistics, not its layers.

#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "client/json_string.h"
#include "core/elevation_map.h"
#include "locus/v1/elevation_map.pb.h"

namespace locus::client {

// A JSON object: rows, cols, resolution_m, origin_m, extent_m,
// reference_frame (the enum name), map_in_world (translation_m, rotation
// w/x/y/z), label_counts (recounted from the label layer), statistics (the
// server's MapStatistics) and summaries (min/max/mean) of the KNOWN
// elevations and stddevs and of the OCCLUDED upper bounds; null where there
// is no such cell. The layers themselves are not included.
std::string ElevationMapToJson(const core::ElevationMap& map, v1::ReferenceFrame reference_frame);

// Writes ElevationMapToJson to `path`; FAILED_PRECONDITION naming it when
// it cannot be written.
absl::Status WriteElevationMapJson(const core::ElevationMap& map,
                                   v1::ReferenceFrame reference_frame, const std::string& path);

}  // namespace locus::client

#endif  // LOCUS_CLIENT_MAP_JSON_H_
