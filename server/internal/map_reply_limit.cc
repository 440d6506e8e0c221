#include "server/internal/map_reply_limit.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_format.h"
#include "core/grid_geometry.h"
#include "core/polygon.h"

namespace locus::server::internal {

absl::Status CheckMapFitsReply(const core::MapSpec& spec, int64_t max_cells,
                               int64_t max_reply_bytes) {
  const int64_t cells_in_reply =
      std::max<int64_t>(0, (max_reply_bytes - kMapReplyFixedBytes) / kMapReplyBytesPerCell);
  const int64_t limit = std::min(max_cells, cells_in_reply);
  if (core::GridCoveringPolygon(spec.polygon, spec.resolution_m, limit).ok()) {
    return absl::OkStatus();
  }
  // The grid's size for the message, as core::GridCoveringPolygon lays it
  // (in double: it may not fit an int).
  const auto [lo, hi] = core::PolygonBounds(spec.polygon);
  const double resolution_m = spec.resolution_m;
  const double cols =
      std::max(1.0, std::ceil(hi.x() / resolution_m) - std::floor(lo.x() / resolution_m));
  const double rows =
      std::max(1.0, std::ceil(hi.y() / resolution_m) - std::floor(lo.y() / resolution_m));
  const double cells = rows * cols;
  const std::string grid =
      absl::StrFormat("resolution_m: %g m over this polygon makes %.0f x %.0f = %.0f cells",
                      resolution_m, rows, cols, cells);
  if (cells > static_cast<double>(max_cells)) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s, above the server's limit of %d cells per map; ask for a coarser resolution_m or a "
        "smaller polygon",
        grid, max_cells));
  }
  return absl::InvalidArgumentError(absl::StrFormat(
      "%s, a reply of %.0f bytes (%d per cell), above the server's limit of %d bytes per "
      "message (%d cells); ask for a coarser resolution_m or a smaller polygon",
      grid, cells * kMapReplyBytesPerCell + kMapReplyFixedBytes, kMapReplyBytesPerCell,
      max_reply_bytes, cells_in_reply));
}

}  // namespace locus::server::internal
