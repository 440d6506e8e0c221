#ifndef LOCUS_TESTS_PROTO_TEST_FRAMES_H_
#define LOCUS_TESTS_PROTO_TEST_FRAMES_H_

// Valid, fully populated frames for the proto and storage tests.

#include <cstdint>
#include <random>
#include <string>

#include "core/pose.h"
#include "core/range_frame.h"
#include "core/scanner_model.h"

namespace locus::testing {

// A valid frame whose every field differs from its default; samples are
// drawn from a generator seeded with `seed` (reproducible).
inline core::RangeFrame MakeTestFrame(std::string source_id, uint64_t frame_id, int64_t acquired_ns,
                                      int rows = 24, int cols = 40, uint32_t seed = 7) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> counts(0, core::kMaxCounts12Bit);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);

  core::RangeFrame frame;
  frame.source_id = std::move(source_id);
  frame.frame_id = frame_id;
  frame.acquired_ns = acquired_ns;
  frame.scanner.rows = rows;
  frame.scanner.cols = cols;
  frame.scanner.azimuth_fov_rad = 1.0 + 0.01 * unit(rng);
  frame.scanner.elevation_fov_rad = 0.9 + 0.01 * unit(rng);
  frame.conversion.offset_m = 0.25;
  frame.conversion.scale_m_per_count = 40.0 / 4096.0 * 1.01;
  frame.conversion.ambiguity_interval_m = 40.5;
  frame.conversion.range_stddev_m = 0.12;
  const std::size_t pixels = static_cast<std::size_t>(rows) * cols;
  frame.range_counts.resize(pixels);
  frame.reflectance.resize(pixels);
  for (std::size_t i = 0; i < pixels; ++i) {
    frame.range_counts[i] = static_cast<uint16_t>(counts(rng));
    frame.reflectance[i] = static_cast<uint16_t>(counts(rng));
  }
  frame.robot.body_in_world =
      core::PoseFromTranslationRpy({3.0 + unit(rng), -2.0 + unit(rng), 0.5 + 0.1 * unit(rng)},
                                   0.05 * unit(rng), 0.05 * unit(rng), 3.0 * unit(rng));
  // A hexapod's six legs, without geometry of their own.
  frame.robot.legs.resize(6);
  for (std::size_t leg = 0; leg < frame.robot.legs.size(); ++leg) {
    frame.robot.legs[leg].foot_in_body_m = {unit(rng), unit(rng), -1.0 + 0.1 * unit(rng)};
    frame.robot.legs[leg].in_contact = leg % 2 == 0;
  }
  frame.sensor_in_body =
      core::PoseFromTranslationRpy({0.3, 0.0, 1.2 + 0.01 * unit(rng)}, 0.0, 0.45, 0.01);
  frame.sensor_in_world = frame.robot.body_in_world * frame.sensor_in_body;
  frame.sensor_temperature_c = 31.5;
  return frame;
}

}  // namespace locus::testing

#endif  // LOCUS_TESTS_PROTO_TEST_FRAMES_H_
