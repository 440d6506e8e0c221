#ifndef LOCUS_STORAGE_FRAME_INFO_H_
#define LOCUS_STORAGE_FRAME_INFO_H_

#include <cstdint>
#include <string>

#include "Eigen/Core"
#include "core/pose.h"
#include "core/preprocessed_frame.h"
#include "core/range_frame.h"
#include "core/scanner_model.h"

namespace locus::storage {

// What identifies a stored frame; re-sending the same key is harmless.
struct FrameKey {
  std::string source_id;
  uint64_t frame_id = 0;
  friend bool operator==(const FrameKey&, const FrameKey&) = default;
};

// Everything about a stored preprocessed frame but its pixels: the tags, the
// scanner, where it looked from and where its valid points lie. Small (under
// 1 KB), so the Image Queue Manager keeps one for every stored frame while
// the pixels stay on disk or in its cache.
struct FrameInfo {
  FrameKey key;
  int64_t acquired_ns = 0;  // ns since the Unix epoch, the robot's clock
  // When the store took the frame: the server's clock, ns since the Unix
  // epoch. Retention ages frames by it. (Records written before it was
  // kept read back with their acquisition time here.)
  int64_t received_ns = 0;
  core::ScannerModel scanner;
  core::RangeConversion conversion;
  core::RobotState robot;
  core::Pose3 sensor_in_body = core::Pose3::Identity();
  core::Pose3 sensor_in_world = core::Pose3::Identity();
  core::Pose3 world_in_sensor = core::Pose3::Identity();
  double sensor_temperature_c = 20.0;
  // Pixels that passed preprocessing, and the world-frame bounding box of
  // their points (empty, min > max, when there are none).
  int valid_pixels = 0;
  Eigen::Vector3d points_min_world_m = Eigen::Vector3d::Constant(1.0);
  Eigen::Vector3d points_max_world_m = Eigen::Vector3d::Constant(-1.0);
  core::PreprocessStats stats;
  // Bytes of the frame's stored record (0 when not known).
  uint64_t stored_bytes = 0;
};

// The info of a preprocessed frame (received_ns and stored_bytes left 0).
FrameInfo InfoOf(const core::PreprocessedFrame& frame);

// The tags of the RangeFrame an info describes (samples left empty).
core::RangeFrame TagsOf(const FrameInfo& info);

}  // namespace locus::storage

#endif  // LOCUS_STORAGE_FRAME_INFO_H_
