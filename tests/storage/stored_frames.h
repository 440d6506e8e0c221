#ifndef LOCUS_TESTS_STORAGE_STORED_FRAMES_H_
#define LOCUS_TESTS_STORAGE_STORED_FRAMES_H_

// Preprocessed frames for the storage tests, and the checks that a stored
// frame came back whole.

#include <cstdint>
#include <string>

#include "core/preprocessed_frame.h"
#include "gtest/gtest.h"
#include "opencv2/core.hpp"
#include "tests/proto/test_frames.h"

namespace locus::testing {

// MakeTestFrame's frame, preprocessed (every field set, random samples).
inline core::PreprocessedFrame MakeStoredFrame(std::string source_id, uint64_t frame_id,
                                               int64_t acquired_ns, int rows = 24, int cols = 40,
                                               uint32_t seed = 7) {
  absl::StatusOr<core::PreprocessedFrame> frame = core::PreprocessFrame(
      MakeTestFrame(std::move(source_id), frame_id, acquired_ns, rows, cols, seed));
  EXPECT_TRUE(frame.ok()) << frame.status();
  return frame.ok() ? *std::move(frame) : core::PreprocessedFrame{};
}

// Bit-identical images (NaN where NaN).
inline bool SameBits(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int r = 0; r < a.rows; ++r) {
    if (std::memcmp(a.ptr(r), b.ptr(r), a.cols * a.elemSize()) != 0) return false;
  }
  return true;
}

inline void ExpectSameTags(const core::RangeFrame& a, const core::RangeFrame& b) {
  EXPECT_EQ(a.source_id, b.source_id);
  EXPECT_EQ(a.frame_id, b.frame_id);
  EXPECT_EQ(a.acquired_ns, b.acquired_ns);
  EXPECT_EQ(a.scanner.rows, b.scanner.rows);
  EXPECT_EQ(a.scanner.cols, b.scanner.cols);
  EXPECT_EQ(a.scanner.azimuth_fov_rad, b.scanner.azimuth_fov_rad);
  EXPECT_EQ(a.scanner.elevation_fov_rad, b.scanner.elevation_fov_rad);
  EXPECT_EQ(a.conversion.offset_m, b.conversion.offset_m);
  EXPECT_EQ(a.conversion.scale_m_per_count, b.conversion.scale_m_per_count);
  EXPECT_EQ(a.conversion.ambiguity_interval_m, b.conversion.ambiguity_interval_m);
  EXPECT_EQ(a.conversion.range_stddev_m, b.conversion.range_stddev_m);
  EXPECT_EQ(a.range_counts, b.range_counts);
  EXPECT_EQ(a.reflectance, b.reflectance);
  EXPECT_EQ(a.sensor_in_world.matrix(), b.sensor_in_world.matrix());
  EXPECT_EQ(a.sensor_in_body.matrix(), b.sensor_in_body.matrix());
  EXPECT_EQ(a.robot.body_in_world.matrix(), b.robot.body_in_world.matrix());
  ASSERT_EQ(a.robot.legs.size(), b.robot.legs.size());
  for (std::size_t leg = 0; leg < a.robot.legs.size(); ++leg) {
    EXPECT_EQ(a.robot.legs[leg].foot_in_body_m, b.robot.legs[leg].foot_in_body_m);
    EXPECT_EQ(a.robot.legs[leg].in_contact, b.robot.legs[leg].in_contact);
    EXPECT_EQ(a.robot.legs[leg].hip_in_body_m, b.robot.legs[leg].hip_in_body_m);
    EXPECT_EQ(a.robot.legs[leg].radius_m, b.robot.legs[leg].radius_m);
  }
  EXPECT_EQ(a.sensor_temperature_c, b.sensor_temperature_c);
}

// Everything a preprocessed frame holds, bit for bit (the range pyramid is
// rebuilt from range_m and quad_ok, so it follows).
inline void ExpectSameFrame(const core::PreprocessedFrame& a, const core::PreprocessedFrame& b) {
  ExpectSameTags(a.frame, b.frame);
  EXPECT_EQ(a.world_in_sensor.matrix(), b.world_in_sensor.matrix());
  EXPECT_TRUE(SameBits(a.range_m, b.range_m));
  EXPECT_TRUE(SameBits(a.quad_ok, b.quad_ok));
  EXPECT_TRUE(SameBits(a.edges, b.edges));
  EXPECT_TRUE(SameBits(a.invalid_reason, b.invalid_reason));
  EXPECT_EQ(a.valid_pixels, b.valid_pixels);
  EXPECT_EQ(a.points_min_world_m, b.points_min_world_m);
  EXPECT_EQ(a.points_max_world_m, b.points_max_world_m);
  EXPECT_EQ(a.stats.no_return, b.stats.no_return);
  EXPECT_EQ(a.stats.known_region_defects, b.stats.known_region_defects);
  EXPECT_EQ(a.stats.low_reflectance, b.stats.low_reflectance);
  EXPECT_EQ(a.stats.beyond_ambiguity, b.stats.beyond_ambiguity);
  EXPECT_EQ(a.stats.robot_legs, b.stats.robot_legs);
  EXPECT_EQ(a.stats.mixed_pixels, b.stats.mixed_pixels);
  EXPECT_EQ(a.stats.edge_pixels, b.stats.edge_pixels);
  EXPECT_EQ(a.stats.quads_rejected_by_spread, b.stats.quads_rejected_by_spread);
  // The pyramid answers as the original's does.
  const int quad_rows = a.quad_ok.rows, quad_cols = a.quad_ok.cols;
  for (int r = 0; r < quad_rows; r += 3) {
    for (int c = 0; c < quad_cols; c += 5) {
      const float x = a.range_pyramid.MinInterpolableRange(r, c, r + 7, c + 9);
      const float y = b.range_pyramid.MinInterpolableRange(r, c, r + 7, c + 9);
      EXPECT_TRUE(x == y || (std::isnan(x) && std::isnan(y))) << r << ", " << c;
    }
  }
}

}  // namespace locus::testing

#endif  // LOCUS_TESTS_STORAGE_STORED_FRAMES_H_
