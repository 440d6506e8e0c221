#ifndef LOCUS_TESTS_SUPPORT_PREPROCESSED_WALK_H_
#define LOCUS_TESTS_SUPPORT_PREPROCESSED_WALK_H_

// The frames of a simulated walk, preprocessed, newest first: what the
// Local Terrain Mapper is handed.

#include <memory>
#include <vector>

#include "absl/status/statusor.h"
#include "core/preprocessed_frame.h"
#include "sensor_bridge/sim/walk.h"

namespace locus::testing {

struct PreprocessedWalk {
  std::vector<std::unique_ptr<core::PreprocessedFrame>> frames;  // acquisition order
  std::vector<const core::PreprocessedFrame*> newest_first;
};

// Acquires `count` frames from `walk` and preprocesses them.
inline absl::StatusOr<PreprocessedWalk> AcquireAndPreprocess(sim::SimulatedWalk& walk, int count) {
  PreprocessedWalk out;
  for (int i = 0; i < count; ++i) {
    absl::StatusOr<core::PreprocessedFrame> frame = core::PreprocessFrame(walk.NextFrame());
    if (!frame.ok()) return frame.status();
    out.frames.push_back(std::make_unique<core::PreprocessedFrame>(*std::move(frame)));
  }
  for (auto it = out.frames.rbegin(); it != out.frames.rend(); ++it)
    out.newest_first.push_back(it->get());
  return out;
}

// The ground a default walk of 10 frames from the origin sees: from 1.5 m
// ahead of the start to about 8 m ahead of the last pose (x = 4.5 m), 3 m to
// either side.
inline core::Polygon2 GroundSeenByTenStepWalk() {
  return core::Polygon2{{{1.5, -3.0}, {12.0, -3.0}, {12.0, 3.0}, {1.5, 3.0}}};
}

}  // namespace locus::testing

#endif  // LOCUS_TESTS_SUPPORT_PREPROCESSED_WALK_H_
