#ifndef LOCUS_SERVER_MAP_BUDGET_H_
#define LOCUS_SERVER_MAP_BUDGET_H_

#include <cstddef>

namespace locus::server {

// What one elevation map may hold and examine, however many frames the
// store holds over its region.
struct MapBudget {
  // Decoded-frame bytes (DecodedFrameBytes) one map holds at once
  // (--map_frame_budget_mb): its frames are loaded newest first in batches
  // within this, each released before the next is loaded; a batch holds at
  // least one frame, however large.
  std::size_t frame_bytes = std::size_t{32} << 20;
  // Most frames one map examines: the newest that see its prism. A request's
  // max_images of 0 (no cap) or above this examines this many.
  int max_frames = 256;
};

}  // namespace locus::server

#endif  // LOCUS_SERVER_MAP_BUDGET_H_
