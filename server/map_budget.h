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
  // A cell takes no older frame once this many frames have said something
  // of it, KNOWN or OCCLUDED, or twice as many have had it in view
  // (core::LocusSolverOptions::settle_views; 0: every frame up to
  // max_frames): a map over ground that the newest frames cover examines a
  // bounded number of them, however many older ones the store holds there.
  // Under the newest policy only cells that the newer frames shadow
  // (OCCLUDED in each), or had in view without placing them, can differ
  // from the map of every frame; under the fused policy a cell fuses at
  // most the newest 8 frames that place or bound it (the noise part of its
  // variance is 1/8 of one frame's by then; the fit's shared part does not
  // average down at all).
  int settle_views = 8;
  // After a map's first batch, pass over the frames that can say nothing of
  // its cells still open without reading them (internal::MaySayAnythingOf).
  // The map is the same either way; off only to measure what it saves
  // (tests/bench/locus_store_size_bench).
  bool pass_over_settled = true;
};

}  // namespace locus::server

#endif  // LOCUS_SERVER_MAP_BUDGET_H_
