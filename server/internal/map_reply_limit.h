#ifndef LOCUS_SERVER_INTERNAL_MAP_REPLY_LIMIT_H_
#define LOCUS_SERVER_INTERNAL_MAP_REPLY_LIMIT_H_

#include <cstdint>

#include "absl/status/status.h"
#include "core/locus_solver.h"

namespace locus::server::internal {

// What a locus.v1.ElevationMap reply takes on the wire: per cell, the three
// float32 layers (elevation_m, upper_bound_m, stddev_m) and the uint8 label;
// besides, at most kMapReplyFixedBytes for the geometry, pose, statistics
// and the layers' tags and lengths.
inline constexpr int64_t kMapReplyBytesPerCell = 3 * sizeof(float) + sizeof(uint8_t);
inline constexpr int64_t kMapReplyFixedBytes = 1024;

// OK when the grid of `spec` (a valid polygon and resolution) has at most
// `max_cells` cells and its reply fits in `max_reply_bytes`; otherwise
// INVALID_ARGUMENT naming resolution_m, the grid's rows, cols and cells, the
// reply's bytes and the limit it passes: a request beyond a hard limit is
// the client's to change, not to retry. Geometry only, so a map that could
// never be sent costs no work.
absl::Status CheckMapFitsReply(const core::MapSpec& spec, int64_t max_cells,
                               int64_t max_reply_bytes);

}  // namespace locus::server::internal

#endif  // LOCUS_SERVER_INTERNAL_MAP_REPLY_LIMIT_H_
