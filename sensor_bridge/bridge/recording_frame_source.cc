#include "sensor_bridge/bridge/recording_frame_source.h"

#include <utility>

namespace locus::bridge {

RecordingFrameSource::RecordingFrameSource(std::unique_ptr<FrameSource> source,
                                           std::unique_ptr<FrameLogWriter> log)
    : source_(std::move(source)), log_(std::move(log)) {}

absl::StatusOr<std::optional<core::RangeFrame>> RecordingFrameSource::Next() {
  return FrameFromWire(NextToSend());
}

absl::StatusOr<std::optional<v1::Frame>> RecordingFrameSource::NextToSend() {
  absl::StatusOr<std::optional<v1::Frame>> wire = source_->NextToSend();
  if (!wire.ok() || !wire->has_value()) return wire;
  if (absl::Status written = log_->Append(**wire); !written.ok()) return written;
  return wire;
}

}  // namespace locus::bridge
