#include "sensor_bridge/bridge/log_frame_source.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"

namespace locus::bridge {

absl::StatusOr<ReplayRate> ParseReplayRate(std::string_view name) {
  if (name == "recorded") return ReplayRate::kRecorded;
  if (name == "max") return ReplayRate::kMax;
  return absl::InvalidArgumentError(absl::StrCat(
      "--rate: \"", absl::string_view(name.data(), name.size()), "\" is not one of recorded, max"));
}

absl::StatusOr<std::unique_ptr<LogFrameSource>> LogFrameSource::Open(const std::string& path,
                                                                     ReplayRate rate) {
  absl::StatusOr<std::unique_ptr<FrameLogReader>> reader = FrameLogReader::Open(path);
  if (!reader.ok()) return reader.status();
  return std::unique_ptr<LogFrameSource>(new LogFrameSource(*std::move(reader), rate));
}

LogFrameSource::LogFrameSource(std::unique_ptr<FrameLogReader> reader, ReplayRate rate)
    : reader_(std::move(reader)), rate_(rate) {}

absl::StatusOr<std::optional<core::RangeFrame>> LogFrameSource::Next() {
  return FrameFromWire(NextToSend());
}

absl::StatusOr<std::optional<v1::Frame>> LogFrameSource::NextToSend() {
  absl::StatusOr<std::optional<v1::Frame>> wire = reader_->Next();
  if (!wire.ok() || !wire->has_value() || rate_ == ReplayRate::kMax) return wire;
  const int64_t acquired_ns = (*wire)->acquired_ns();
  if (!first_acquired_ns_.has_value()) {
    first_acquired_ns_ = acquired_ns;
    first_sent_ = absl::Now();
  } else {
    absl::SleepFor(first_sent_ + absl::Nanoseconds(acquired_ns - *first_acquired_ns_) -
                   absl::Now());
  }
  return wire;
}

}  // namespace locus::bridge
