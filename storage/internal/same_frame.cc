#include "storage/internal/same_frame.h"

#include <string_view>

#include "absl/strings/str_cat.h"

namespace locus::storage::internal {
namespace {

bool SamePose(const core::Pose3& a, const core::Pose3& b) { return a.matrix() == b.matrix(); }

bool SameRobot(const core::RobotState& a, const core::RobotState& b) {
  if (!SamePose(a.body_in_world, b.body_in_world)) return false;
  if (a.legs.size() != b.legs.size()) return false;
  for (std::size_t leg = 0; leg < a.legs.size(); ++leg) {
    const core::LegState& x = a.legs[leg];
    const core::LegState& y = b.legs[leg];
    if (x.foot_in_body_m != y.foot_in_body_m || x.in_contact != y.in_contact ||
        x.hip_in_body_m != y.hip_in_body_m || x.radius_m != y.radius_m) {
      return false;
    }
  }
  return true;
}

// The wire name of the first field in which the two differ; empty when none.
std::string_view FirstDifference(const core::RangeFrame& a, const core::RangeFrame& b) {
  if (a.acquired_ns != b.acquired_ns) return "acquired_ns";
  if (a.scanner.rows != b.scanner.rows || a.scanner.cols != b.scanner.cols ||
      a.scanner.azimuth_fov_rad != b.scanner.azimuth_fov_rad ||
      a.scanner.elevation_fov_rad != b.scanner.elevation_fov_rad) {
    return "scanner";
  }
  if (a.conversion.offset_m != b.conversion.offset_m ||
      a.conversion.scale_m_per_count != b.conversion.scale_m_per_count ||
      a.conversion.ambiguity_interval_m != b.conversion.ambiguity_interval_m ||
      a.conversion.range_stddev_m != b.conversion.range_stddev_m) {
    return "range_conversion";
  }
  if (a.range_counts != b.range_counts) return "range_counts";
  if (a.reflectance != b.reflectance) return "reflectance";
  if (!SameRobot(a.robot, b.robot)) return "robot";
  if (!SamePose(a.sensor_in_body, b.sensor_in_body)) return "sensor_in_body";
  if (!SamePose(a.sensor_in_world, b.sensor_in_world)) return "sensor_in_world";
  if (a.sensor_temperature_c != b.sensor_temperature_c) return "sensor_temperature_c";
  return {};
}

absl::Status Conflict(const core::RangeFrame& sent, std::string_view differs) {
  return absl::AlreadyExistsError(
      absl::StrCat("frame ", sent.source_id, "/", sent.frame_id,
                   ": another frame is already stored under this (source_id, frame_id) (frame.",
                   absl::string_view(differs.data(), differs.size()),
                   " differs); the stored frame is kept and this one is not stored"));
}

}  // namespace

absl::Status CheckSameFrame(const core::RangeFrame& stored, const core::RangeFrame& sent) {
  const std::string_view differs = FirstDifference(stored, sent);
  if (differs.empty()) return absl::OkStatus();
  return Conflict(sent, differs);
}

absl::Status CheckSameIndexedFrame(const FrameInfo& indexed, const FrameInfo& sent) {
  const core::RangeFrame sent_tags = TagsOf(sent);
  std::string_view differs = FirstDifference(TagsOf(indexed), sent_tags);
  if (differs.empty() && (indexed.valid_pixels != sent.valid_pixels ||
                          indexed.points_min_world_m != sent.points_min_world_m ||
                          indexed.points_max_world_m != sent.points_max_world_m)) {
    differs = "range_counts";
  }
  if (differs.empty()) return absl::OkStatus();
  return Conflict(sent_tags, differs);
}

}  // namespace locus::storage::internal
