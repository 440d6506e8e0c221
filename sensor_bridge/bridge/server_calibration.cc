#include "sensor_bridge/bridge/server_calibration.h"

#include <utility>

#include "Eigen/Geometry"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/time.h"
#include "proto/calibration_conversions.h"

namespace locus::bridge {

std::string DescribeCalibration(const std::string& source_id,
                                const core::SensorCalibration& calibration) {
  const Eigen::Vector3d t = calibration.sensor_in_body.translation();
  // Z-Y-X, as core::PoseFromTranslationRpy composes them.
  const Eigen::Vector3d ypr = calibration.sensor_in_body.linear().eulerAngles(2, 1, 0);
  return absl::StrFormat(
      "the server's for %s (fitted %s, accuracy %.4f m): x %.4f y %.4f z %.4f m, roll %.4f "
      "pitch %.4f yaw %.4f rad",
      source_id,
      absl::FormatTime("%Y-%m-%dT%H:%M:%SZ", absl::FromUnixNanos(calibration.fitted_ns),
                       absl::UTCTimeZone()),
      calibration.accuracy_m, t.x(), t.y(), t.z(), ypr[2], ypr[1], ypr[0]);
}

std::string ServerCalibration::Fetch(client::TerrainMapClient& client) {
  v1::CalibrationRequest request;
  request.set_source_id(source_id_);
  const absl::StatusOr<v1::Calibration> reply = client.GetCalibration(request);
  std::string line;
  std::optional<core::SensorCalibration> fetched;
  if (reply.ok()) {
    v1::SetCalibrationRequest wire;
    *wire.mutable_calibration() = *reply;
    absl::StatusOr<proto::ParsedCalibration> parsed = proto::CalibrationFromProto(wire);
    if (parsed.ok()) {
      fetched = parsed->calibration;
      line = DescribeCalibration(source_id_, parsed->calibration);
    } else {
      line = absl::StrCat("the source's own: the server's for ", source_id_, " is not usable (",
                          parsed.status().message(), ")");
    }
  } else if (absl::IsNotFound(reply.status())) {
    line = absl::StrCat("the source's own: the server has none for ", source_id_);
  }
  std::lock_guard<std::mutex> lock(mutex_);
  if (line.empty()) {
    // Not answered (down, no permission): what was in use stays.
    line = absl::StrCat(in_use_.has_value() ? "still the server's" : "the source's own",
                        " for now: GetCalibration for ", source_id_, " failed (",
                        absl::StatusCodeToString(reply.status().code()), ": ",
                        reply.status().message(), ")");
  } else {
    in_use_ = fetched;
  }
  if (line == said_) return "";
  said_ = line;
  return absl::StrCat("locus-bridge: calibration: ", line, "\n");
}

void ServerCalibration::Tag(core::RangeFrame& frame) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!in_use_.has_value()) return;
  frame.sensor_in_body = in_use_->sensor_in_body;
  frame.sensor_in_world = frame.robot.body_in_world * frame.sensor_in_body;
}

std::optional<core::SensorCalibration> ServerCalibration::in_use() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return in_use_;
}

absl::StatusOr<std::optional<core::RangeFrame>> CalibratedFrameSource::Next() {
  absl::StatusOr<std::optional<core::RangeFrame>> next = source_->Next();
  if (next.ok() && next->has_value()) calibration_->Tag(**next);
  return next;
}

}  // namespace locus::bridge
