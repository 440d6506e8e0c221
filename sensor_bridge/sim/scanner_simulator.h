#ifndef LOCUS_SENSOR_BRIDGE_SIM_SCANNER_SIMULATOR_H_
#define LOCUS_SENSOR_BRIDGE_SIM_SCANNER_SIMULATOR_H_

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "core/pose.h"
#include "core/preprocessing/leg_mask.h"
#include "core/range_frame.h"
#include "core/scanner_model.h"
#include "opencv2/core.hpp"
#include "sensor_bridge/sim/height_field.h"

namespace locus::sim {

// The defects and disqualifying effects of the paper's section 4.2, each
// switchable (all off by default: the ideal scanner). Each corrupts pixels
// that AcquireWithTruth reports in its ArtefactMasks.
struct ArtefactOptions {
  // Exit-window coating: a fixed, smooth per-pixel range offset of at most
  // amplitude_m (CoatingOffsets()); WriteCoatingCalibration writes it in the
  // core calibration format so preprocessing can undo it.
  struct Coating {
    bool enabled = false;
    double amplitude_m = 0.10;
  } coating;
  // Exit aperture: pixels within radius_px of a bottom corner (as
  // core::InBottomCorner) read factor * true range, factor uniform in
  // [min_factor, max_factor] per pixel.
  struct BottomCorners {
    bool enabled = false;
    double radius_px = 20.0;
    double min_factor = 0.3;
    double max_factor = 0.8;
  } bottom_corners;
  // Dark material: discs on the ground (world x-y), at most one per square
  // cell of cell_m, present with `probability`, radius uniform in
  // [min_radius_m, max_radius_m]; their reflectance is scaled by albedo and
  // their range reads shortening_m short.
  struct DarkPatches {
    bool enabled = false;
    double cell_m = 2.0;
    double probability = 0.3;
    double min_radius_m = 0.3;
    double max_radius_m = 0.9;
    double albedo = 0.02;
    double shortening_m = 0.4;
    uint64_t seed = 1;
  } dark_patches;
  // Mixed pixels: a pixel whose left neighbour (the object's right-hand
  // side, from the sensor) is nearer by more than min_jump_m reads the blend
  // w * near + (1 - w) * far, w uniform in [min_weight, max_weight].
  struct MixedPixels {
    bool enabled = false;
    double min_jump_m = 0.8;
    double min_weight = 0.2;
    double max_weight = 0.8;
  } mixed_pixels;
  // Folding: surfaces are seen up to max_range_m even beyond the ambiguity
  // interval A (up to just under 2 A), and a range R >= A reads R - A.
  struct Wrap {
    bool enabled = false;
  } wrap;
  // The robot's legs: capsules of the geometry's radius from each hip to
  // its foot (the frame's robot state), ray-cast in front of the terrain.
  struct Legs {
    bool enabled = false;
    core::LegGeometry geometry = core::HexapodLegGeometry();
    // > 0: a sphere of this radius (metres) centred on each foot, of
    // reflectance foot_marker_counts (a retro-reflective pad: the bright,
    // compact blob scanner-to-body calibration finds, paper section 3).
    double foot_marker_radius_m = 0.0;
    uint16_t foot_marker_counts = 4095;
  } legs;
};

// rows x cols each: 255 where the artefact corrupted a pixel with a return.
struct ArtefactMasks {
  cv::Mat1b coating;
  cv::Mat1b bottom_corners;
  cv::Mat1b dark_patches;
  cv::Mat1b mixed_pixels;
  cv::Mat1b beyond_ambiguity;
  cv::Mat1b legs;
  // 255 where any artefact corrupted the pixel.
  cv::Mat1b Any() const;
};

// Range errors that change with the scene (paper, section 6; off by
// default). With the temperature drift (ScannerSimOptions::range_bias_m,
// set per frame: sensor_bridge/sim/drift_walk.h) they are the paper's three
// causes of time-varying elevation error.
struct SceneRangeErrors {
  // Reflectance: a terrain return of albedo a (ScannerSimOptions::albedo)
  // reads (1 - a) * dark_bias_m long: darker objects appear farther. 0: off.
  double dark_bias_m = 0.0;
  // Incidence: the range noise's sigma is divided by
  // max(cos(incidence), min_cos_incidence) (a grazing return is weaker and
  // noisier than a perpendicular one).
  bool incidence_noise = false;
  double min_cos_incidence = 0.2;
};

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
  ArtefactOptions artefacts;
  // The ground's albedo at world (x, y), in [0, 1] (clamped): it scales the
  // reflectance of a terrain hit (a terrain-type map, dem_scenario.h), and
  // with scene_errors.dark_bias_m its range. Empty: 1 everywhere.
  std::function<double(double x_m, double y_m)> albedo;
  SceneRangeErrors scene_errors;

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

// A frame with the truth behind it.
struct FrameWithTruth {
  core::RangeFrame frame;
  ArtefactMasks masks;
  // rows x cols: the noiseless, unfolded range (metres) of the scene the
  // scanner saw (terrain, and the legs when they are on); NaN for no return.
  cv::Mat1f true_range_m;
};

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
  //  * range_counts = CountsFromMetres(true range + bias + N(0, sigma^2)),
  //    with options().scene_errors' bias and sigma where they are on;
  //  * reflectance in [1, 4095] for a hit, falling with the incidence angle
  //    and with range; 0 (with counts 0) for no return: no surface within
  //    the effective maximum range or before the ray leaves the terrain;
  //  * conversion.range_stddev_m = max(sigma, scale_m_per_count / sqrt(12));
  //  * robot, sensor_in_body, sensor_in_world and the identity as given.
  core::RangeFrame Acquire(const core::RobotState& robot, const core::Pose3& sensor_in_body,
                           std::string source_id, uint64_t frame_id, int64_t acquired_ns) const;

  // As Acquire, with the artefacts of options().artefacts applied and the
  // masks of the pixels they corrupted. Acquire(...) equals its frame.
  FrameWithTruth AcquireWithTruth(const core::RobotState& robot, const core::Pose3& sensor_in_body,
                                  std::string source_id, uint64_t frame_id,
                                  int64_t acquired_ns) const;

  // rows x cols: the coating's range offset (metres) of each pixel (zero
  // when the coating artefact is off).
  cv::Mat1f CoatingOffsets() const;
  // Writes CoatingOffsets() as a core range correction file
  // (core/preprocessing/known_region_defects.h).
  absl::Status WriteCoatingCalibration(const std::string& path) const;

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
    bool on_leg = false;
    bool dark = false;
    float albedo = 1.0f;  // options_.albedo at the hit
    bool foot_marker = false;
  };
  // `robot` non-null: the legs are cast too (when that artefact is on).
  std::vector<PixelHit> CastFrame(const core::Pose3& sensor_in_world,
                                  const core::RobotState* robot = nullptr,
                                  const core::Pose3* sensor_in_body = nullptr) const;
  bool InDarkPatch(double x_m, double y_m) const;
  uint16_t ReflectanceCounts(const PixelHit& hit) const;
  // The range noise's sigma for the hit (SceneRangeErrors::incidence_noise).
  double NoiseSigmaM(const PixelHit& hit) const;

  const HeightField* terrain_;
  ScannerSimOptions options_;
  uint64_t seed_;
  double max_range_m_;
};

}  // namespace locus::sim

#endif  // LOCUS_SENSOR_BRIDGE_SIM_SCANNER_SIMULATOR_H_
