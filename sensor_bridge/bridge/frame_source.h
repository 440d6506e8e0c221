#ifndef LOCUS_SENSOR_BRIDGE_BRIDGE_FRAME_SOURCE_H_
#define LOCUS_SENSOR_BRIDGE_BRIDGE_FRAME_SOURCE_H_

// Where the Perception Imaging Manager's frames come from: the scanner, a
// recorded log ("virtual images") or the simulator ("synthetic images").

#include <optional>

#include "absl/status/statusor.h"
#include "core/range_frame.h"

namespace locus::bridge {

class FrameSource {
 public:
  virtual ~FrameSource() = default;

  // The next tagged frame, nullopt after the last one, or an error (the
  // source cannot go on).
  virtual absl::StatusOr<std::optional<core::RangeFrame>> Next() = 0;
};

}  // namespace locus::bridge

#endif  // LOCUS_SENSOR_BRIDGE_BRIDGE_FRAME_SOURCE_H_
