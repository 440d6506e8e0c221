#ifndef LOCUS_SENSOR_BRIDGE_BRIDGE_RECORDING_FRAME_SOURCE_H_
#define LOCUS_SENSOR_BRIDGE_BRIDGE_RECORDING_FRAME_SOURCE_H_

// `--record FILE`: any source, with every frame it hands on written to a
// frame log (frame_log.h) first, exactly as it is sent.

#include <memory>
#include <optional>

#include "absl/status/statusor.h"
#include "sensor_bridge/bridge/frame_log.h"
#include "sensor_bridge/bridge/frame_source.h"

namespace locus::bridge {

class RecordingFrameSource : public FrameSource {
 public:
  // Both non-null.
  RecordingFrameSource(std::unique_ptr<FrameSource> source, std::unique_ptr<FrameLogWriter> log);

  // Records, then converts back (proto::FrameFromProto).
  absl::StatusOr<std::optional<core::RangeFrame>> Next() override;
  // The source's NextToSend(), appended to the log before it is returned; a
  // failed write is an error (a recording with holes would mislead).
  absl::StatusOr<std::optional<v1::Frame>> NextToSend() override;
  // The source's: frames skipped are not recorded (an earlier run did).
  absl::Status SkipFrames(int64_t frames) override { return source_->SkipFrames(frames); }

 private:
  std::unique_ptr<FrameSource> source_;
  std::unique_ptr<FrameLogWriter> log_;
};

}  // namespace locus::bridge

#endif  // LOCUS_SENSOR_BRIDGE_BRIDGE_RECORDING_FRAME_SOURCE_H_
