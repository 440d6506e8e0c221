#ifndef LOCUS_SENSOR_BRIDGE_BRIDGE_LOG_FRAME_SOURCE_H_
#define LOCUS_SENSOR_BRIDGE_BRIDGE_LOG_FRAME_SOURCE_H_

// Virtual images stored previously: the frames of a log written by
// `--record` (frame_log.h), sent again exactly as recorded.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "sensor_bridge/bridge/frame_log.h"
#include "sensor_bridge/bridge/frame_source.h"

namespace locus::bridge {

enum class ReplayRate {
  kRecorded,  // frames as far apart in time as their acquired_ns
  kMax,       // each as soon as the one before is acked
};

// "recorded" or "max"; INVALID_ARGUMENT naming --rate otherwise.
absl::StatusOr<ReplayRate> ParseReplayRate(std::string_view name);

class LogFrameSource : public FrameSource {
 public:
  // FrameLogReader::Open's errors.
  static absl::StatusOr<std::unique_ptr<LogFrameSource>> Open(const std::string& path,
                                                              ReplayRate rate);

  // The recorded frame, converted (proto::FrameFromProto: a frame that is
  // not valid is an error naming its field).
  absl::StatusOr<std::optional<core::RangeFrame>> Next() override;
  // The recorded frame untouched, after waiting for its time at kRecorded:
  // the first at once, frame k when (acquired_ns(k) - acquired_ns(first))
  // has passed since then. FrameLogReader::Next's errors.
  absl::StatusOr<std::optional<v1::Frame>> NextToSend() override;

 private:
  LogFrameSource(std::unique_ptr<FrameLogReader> reader, ReplayRate rate);

  std::unique_ptr<FrameLogReader> reader_;
  ReplayRate rate_;
  std::optional<int64_t> first_acquired_ns_;
  absl::Time first_sent_;
};

}  // namespace locus::bridge

#endif  // LOCUS_SENSOR_BRIDGE_BRIDGE_LOG_FRAME_SOURCE_H_
