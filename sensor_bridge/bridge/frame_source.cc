#include "sensor_bridge/bridge/frame_source.h"

#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "proto/conversions.h"

namespace locus::bridge {

absl::StatusOr<std::optional<v1::Frame>> FrameSource::NextToSend() {
  absl::StatusOr<std::optional<core::RangeFrame>> next = Next();
  if (!next.ok()) return next.status();
  if (!next->has_value()) return std::optional<v1::Frame>();
  v1::Frame wire;
  proto::FrameToProto(**next, &wire);
  return std::optional<v1::Frame>(std::move(wire));
}

std::string SourceIdFromName(std::string_view prefix, std::string_view name) {
  std::string id = absl::StrCat(absl::string_view(prefix.data(), prefix.size()),
                                absl::string_view(name.data(), name.size()));
  for (char& c : id) {
    const bool allowed = absl::ascii_isalnum(static_cast<unsigned char>(c)) || c == '-' ||
                         c == '_' || c == '.' || c == ':';
    if (!allowed) c = '_';
  }
  id.resize(std::min(id.size(), core::kMaxSourceIdLength));
  return id;
}

absl::StatusOr<std::optional<core::RangeFrame>> FrameFromWire(
    absl::StatusOr<std::optional<v1::Frame>> wire) {
  if (!wire.ok()) return wire.status();
  if (!wire->has_value()) return std::optional<core::RangeFrame>();
  absl::StatusOr<core::RangeFrame> frame = proto::FrameFromProto(**wire);
  if (!frame.ok()) {
    return absl::Status(frame.status().code(),
                        absl::StrCat("frame ", (*wire)->source_id(), "/", (*wire)->frame_id(), ": ",
                                     frame.status().message()));
  }
  return std::optional<core::RangeFrame>(*std::move(frame));
}

absl::Status AssignLegs(std::vector<core::LegState> legs, core::RobotState& robot,
                        std::string_view field) {
  if (legs.size() > static_cast<std::size_t>(core::kMaxLegCount)) {
    return absl::InvalidArgumentError(
        absl::StrCat(absl::string_view(field.data(), field.size()), ": ", legs.size(),
                     " legs, a frame holds at most ", core::kMaxLegCount));
  }
  robot.legs = std::move(legs);
  return absl::OkStatus();
}

}  // namespace locus::bridge
