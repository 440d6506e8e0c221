#ifndef LOCUS_SENSOR_BRIDGE_SIM_SCANNER_SIMULATOR_H_
#define LOCUS_SENSOR_BRIDGE_SIM_SCANNER_SIMULATOR_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "core/pose.h"
#include "core/range_frame.h"
#include "core/scanner_model.h"
#include "sensor_bridge/sim/height_field.h"

namespace locus::sim {

// The simulated scanner (DESIGN.md sensor model, the paper's Perceptron).
struct ScannerSimOptions {
  core::ScannerModel scanner;
  // Counts <-> metres. Its range_stddev_m is overwritten in each frame with
  // the precision the simulation actually has (see Acquire).
  core::RangeConversion conversion;
  // One-sigma Gaussian noise added to the true range (metres).
  double range_noise_sigma_m = 0.0;
  // Systematic error added to every measured range (metres), e.g. the
  // paper's temperature drift of ~1 cm per degree F; not disclosed in the
  // frame, as on the real sensor.
  double range_bias_m = 0.0;
  // No return beyond this range (metres), nor beyond the conversion's
  // ambiguity interval or its largest count.
  double max_range_m = 40.0;
  double sensor_temperature_c = 20.0;

  // OK when the scanner and conversion are valid, the sigma is finite and
  // >= 0, the bias finite, max_range_m finite and > 0 and the temperature
  // finite. INVALID_ARGUMENT naming the field otherwise.
  absl::Status Validate() const;
};

// The sensor pose of the default mount, in the body frame (x forward, y
// left, z up): on top of the body at (0.5, 0, 1.5) m, pitched down 55
// degrees about body y. With the body 2 m above flat ground (sensor 3.5 m)
// the image covers the ground from about 0.6-0.8 m to 8-9.5 m ahead of the
// body origin.
core::Pose3 DefaultSensorInBody();

// Ray-casts range frames against a height field. Pixel (r, c) is sample
// r * cols + c; its ray is ScannerModel::RayForPixel(r, c) in the sensor
// frame, rotated into the world by sensor_in_world.
class ScannerSimulator {
 public:
  // `terrain` must outlive the simulator; `options` must be valid (aborts
  // otherwise: check ScannerSimOptions::Validate first). The noise of a frame
  // is a function of (seed, frame_id) alone, so a frame can be reproduced.
  ScannerSimulator(const HeightField& terrain, ScannerSimOptions options, uint64_t seed);
  // A temporary terrain would dangle.
  ScannerSimulator(HeightField&& terrain, ScannerSimOptions options, uint64_t seed) = delete;

  // Acquires one frame with the sensor at body_in_world * sensor_in_body:
  //  * range_counts = CountsFromMetres(true range + bias + N(0, sigma^2));
  //  * reflectance in [1, 4095] for a hit, falling with the incidence angle
  //    and with range; 0 (with counts 0) for no return: no surface within
  //    the effective maximum range or before the ray leaves the terrain;
  //  * conversion.range_stddev_m = max(sigma, scale_m_per_count / sqrt(12));
  //  * robot, sensor_in_body, sensor_in_world and the identity as given.
  core::RangeFrame Acquire(const core::RobotState& robot, const core::Pose3& sensor_in_body,
                           std::string source_id, uint64_t frame_id, int64_t acquired_ns) const;

  // The noiseless, unquantised range (metres) of every pixel, row-major, NaN
  // where Acquire reports no return.
  std::vector<float> TrueRangeImage(const core::Pose3& sensor_in_world) const;

  // The range (metres) beyond which there is no return.
  double effective_max_range_m() const { return max_range_m_; }
  const ScannerSimOptions& options() const { return options_; }
  const HeightField& terrain() const { return *terrain_; }

 private:
  // What one pixel's ray sees; range NaN for no return.
  struct PixelHit {
    float range_m;
    float cos_incidence;
  };
  std::vector<PixelHit> CastFrame(const core::Pose3& sensor_in_world) const;
  uint16_t ReflectanceCounts(const PixelHit& hit) const;

  const HeightField* terrain_;
  ScannerSimOptions options_;
  uint64_t seed_;
  double max_range_m_;
};

}  // namespace locus::sim

#endif  // LOCUS_SENSOR_BRIDGE_SIM_SCANNER_SIMULATOR_H_
