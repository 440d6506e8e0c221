#ifndef LOCUS_SENSOR_BRIDGE_BRIDGE_FRAME_SOURCE_H_
#define LOCUS_SENSOR_BRIDGE_BRIDGE_FRAME_SOURCE_H_

// Where the Perception Imaging Manager's frames come from: the scanner, a
// recorded log ("virtual images") or the simulator ("synthetic images").

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/range_frame.h"
#include "locus/v1/frame.pb.h"

namespace locus::bridge {

class FrameSource {
 public:
  virtual ~FrameSource() = default;

  // The next tagged frame, nullopt after the last one, or an error (the
  // source cannot go on).
  virtual absl::StatusOr<std::optional<core::RangeFrame>> Next() = 0;

  // The next frame as it is sent (what the bridge delivers and records):
  // Next() converted by proto::FrameToProto. A source that reads wire frames
  // (a recorded log) returns them untouched: the pose conversion does not
  // round-trip bit for bit (quaternion -> matrix -> quaternion), and a
  // replay must send the very frames recorded.
  virtual absl::StatusOr<std::optional<v1::Frame>> NextToSend();

  // Resuming a spool: an earlier run took the first `frames` frames; the
  // next Next() is the one after them. UNIMPLEMENTED for a source that
  // cannot be replayed (a live scanner): it goes on from now.
  virtual absl::Status SkipFrames(int64_t frames) {
    if (frames == 0) return absl::OkStatus();
    return absl::UnimplementedError("this source cannot skip frames");
  }
};

// `prefix` + `name`, each character a source id cannot hold (see
// core::ValidateSourceId) replaced by '_', cut to a valid length: a default
// source id made from a file or folder name.
std::string SourceIdFromName(std::string_view prefix, std::string_view name);

// A wire frame (NextToSend's answer) as a core frame, for the sources whose
// Next() reads wire frames: proto::FrameFromProto's errors, prefixed with
// the frame's key.
absl::StatusOr<std::optional<core::RangeFrame>> FrameFromWire(
    absl::StatusOr<std::optional<v1::Frame>> wire);

// Puts a source's leg list into `robot`: INVALID_ARGUMENT naming `field`
// when a frame cannot hold that many legs (core::kMaxLegCount).
absl::Status AssignLegs(std::vector<core::LegState> legs, core::RobotState& robot,
                        std::string_view field);

}  // namespace locus::bridge

#endif  // LOCUS_SENSOR_BRIDGE_BRIDGE_FRAME_SOURCE_H_
