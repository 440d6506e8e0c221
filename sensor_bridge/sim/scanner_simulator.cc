#include "sensor_bridge/sim/scanner_simulator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/status_macros.h"
#include "sensor_bridge/sim/internal/check.h"
#include "sensor_bridge/sim/internal/random.h"

namespace locus::sim {
namespace {

constexpr double kDefaultPitchDownRad = 55.0 * std::numbers::pi / 180.0;
// Reflectance model: a floor plus a Lambertian term that fades with range.
constexpr double kReflectanceFloorCounts = 200.0;
constexpr double kReflectanceSpanCounts = 3800.0;
constexpr double kReflectanceFalloffRangeM = 20.0;

absl::Status CheckFinite(double value, const char* field, bool nonnegative) {
  if (!std::isfinite(value) || (nonnegative && value < 0.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ": must be finite", nonnegative ? " and >= 0" : "", ", got ", value));
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status ScannerSimOptions::Validate() const {
  LOCUS_RETURN_IF_ERROR(scanner.Validate());
  LOCUS_RETURN_IF_ERROR(conversion.Validate());
  LOCUS_RETURN_IF_ERROR(CheckFinite(range_noise_sigma_m, "range_noise_sigma_m", true));
  LOCUS_RETURN_IF_ERROR(CheckFinite(range_bias_m, "range_bias_m", false));
  LOCUS_RETURN_IF_ERROR(CheckFinite(sensor_temperature_c, "sensor_temperature_c", false));
  if (!(std::isfinite(max_range_m) && max_range_m > 0.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_range_m: must be finite and > 0, got ", max_range_m));
  }
  return absl::OkStatus();
}

core::Pose3 DefaultSensorInBody() {
  // R = Ry(pitch): a positive pitch turns the boresight (sensor x) from body
  // +x towards body -z, i.e. down in front of the robot.
  return core::PoseFromTranslationRpy(Eigen::Vector3d(0.5, 0.0, 1.5), 0.0, kDefaultPitchDownRad,
                                      0.0);
}

ScannerSimulator::ScannerSimulator(const HeightField& terrain, ScannerSimOptions options,
                                   uint64_t seed)
    : terrain_(&terrain), options_(options), seed_(seed) {
  internal::CheckOk(options_.Validate(), "ScannerSimulator");
  const core::RangeConversion& conv = options_.conversion;
  max_range_m_ = std::min({options_.max_range_m, conv.ambiguity_interval_m,
                           conv.MetresFromCounts(core::kMaxCounts12Bit)});
}

std::vector<ScannerSimulator::PixelHit> ScannerSimulator::CastFrame(
    const core::Pose3& sensor_in_world) const {
  const core::ScannerModel& scanner = options_.scanner;
  const Eigen::Matrix3d rotation = sensor_in_world.linear();
  const Eigen::Vector3d origin = sensor_in_world.translation();
  std::vector<PixelHit> hits(static_cast<std::size_t>(scanner.rows) * scanner.cols);
  for (int r = 0; r < scanner.rows; ++r) {
    for (int c = 0; c < scanner.cols; ++c) {
      const Eigen::Vector3d dir = (rotation * scanner.RayForPixel(r, c)).normalized();
      PixelHit& hit = hits[static_cast<std::size_t>(r) * scanner.cols + c];
      hit = {std::numeric_limits<float>::quiet_NaN(), 0.0f};
      const std::optional<double> range = terrain_->IntersectRay(origin, dir, max_range_m_);
      if (!range.has_value()) continue;
      const Eigen::Vector3d p = origin + *range * dir;
      hit.range_m = static_cast<float>(*range);
      hit.cos_incidence = static_cast<float>(std::abs(terrain_->NormalAt(p.x(), p.y()).dot(dir)));
    }
  }
  return hits;
}

uint16_t ScannerSimulator::ReflectanceCounts(const PixelHit& hit) const {
  const double falloff = hit.range_m / kReflectanceFalloffRangeM;
  const double counts = kReflectanceFloorCounts +
                        kReflectanceSpanCounts * hit.cos_incidence / (1.0 + falloff * falloff);
  return static_cast<uint16_t>(
      std::clamp(std::round(counts), 1.0, static_cast<double>(core::kMaxCounts12Bit)));
}

core::RangeFrame ScannerSimulator::Acquire(const core::RobotState& robot,
                                           const core::Pose3& sensor_in_body, std::string source_id,
                                           uint64_t frame_id, int64_t acquired_ns) const {
  core::RangeFrame frame;
  frame.source_id = std::move(source_id);
  frame.frame_id = frame_id;
  frame.acquired_ns = acquired_ns;
  frame.scanner = options_.scanner;
  frame.conversion = options_.conversion;
  frame.conversion.range_stddev_m = std::max(
      options_.range_noise_sigma_m, options_.conversion.scale_m_per_count / std::sqrt(12.0));
  frame.robot = robot;
  frame.sensor_in_body = sensor_in_body;
  frame.sensor_in_world = robot.body_in_world * sensor_in_body;
  frame.sensor_temperature_c = options_.sensor_temperature_c;

  const std::vector<PixelHit> hits = CastFrame(frame.sensor_in_world);
  frame.range_counts.assign(hits.size(), 0);
  frame.reflectance.assign(hits.size(), 0);
  internal::Random noise(internal::DeriveSeed(seed_, frame_id));
  for (std::size_t i = 0; i < hits.size(); ++i) {
    // One draw per pixel, hit or not, so a pixel's noise does not depend on
    // what the other pixels see.
    const double error = options_.range_bias_m + options_.range_noise_sigma_m * noise.Gaussian();
    if (std::isnan(hits[i].range_m)) continue;
    frame.range_counts[i] = frame.conversion.CountsFromMetres(hits[i].range_m + error);
    frame.reflectance[i] = ReflectanceCounts(hits[i]);
  }
  return frame;
}

std::vector<float> ScannerSimulator::TrueRangeImage(const core::Pose3& sensor_in_world) const {
  const std::vector<PixelHit> hits = CastFrame(sensor_in_world);
  std::vector<float> ranges(hits.size());
  std::transform(hits.begin(), hits.end(), ranges.begin(),
                 [](const PixelHit& hit) { return hit.range_m; });
  return ranges;
}

}  // namespace locus::sim
