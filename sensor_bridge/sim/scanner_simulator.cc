#include "sensor_bridge/sim/scanner_simulator.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/preprocessing/known_region_defects.h"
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

// Stream of the artefacts' random draws, apart from the range noise.
constexpr uint64_t kArtefactStream = 0xA27EFAC7;
constexpr float kLegCosIncidence = 0.8f;

// Uniform in [0, 1) from a hash.
double HashUniform(uint64_t seed, uint64_t a, uint64_t b, uint64_t k) {
  const uint64_t h =
      internal::DeriveSeed(internal::DeriveSeed(internal::DeriveSeed(seed, a), b), k);
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

// First t > 0 at which the ray t * dir (|dir| = 1) from the origin enters
// the capsule of radius `radius` about segment [a, b]; negative for none.
double RayCapsule(const Eigen::Vector3d& dir, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                  double radius) {
  const Eigen::Vector3d ba = b - a;
  const Eigen::Vector3d oa = -a;
  const double baba = ba.dot(ba), bard = ba.dot(dir), baoa = ba.dot(oa);
  const double rdoa = dir.dot(oa), oaoa = oa.dot(oa);
  const double qa = baba - bard * bard;
  double qb = baba * rdoa - baoa * bard;
  double qc = baba * oaoa - baoa * baoa - radius * radius * baba;
  double h = qb * qb - qa * qc;
  if (h < 0.0) return -1.0;
  if (qa > 1e-12) {
    const double t = (-qb - std::sqrt(h)) / qa;
    const double y = baoa + t * bard;
    if (y > 0.0 && y < baba) return t;
  }
  // The caps.
  double best = -1.0;
  for (const Eigen::Vector3d& centre : {a, b}) {
    const Eigen::Vector3d oc = -centre;
    qb = dir.dot(oc);
    qc = oc.dot(oc) - radius * radius;
    h = qb * qb - qc;
    if (h <= 0.0) continue;
    const double t = -qb - std::sqrt(h);
    if (t > 0.0 && (best < 0.0 || t < best)) best = t;
  }
  return best;
}

// First t > 0 at which the ray t * dir (|dir| = 1) from the origin enters
// the sphere of `radius` about `centre`; negative for none.
double RaySphere(const Eigen::Vector3d& dir, const Eigen::Vector3d& centre, double radius) {
  const double along = dir.dot(centre);
  const double h = along * along - (centre.squaredNorm() - radius * radius);
  if (h < 0.0) return -1.0;
  return along - std::sqrt(h);
}

absl::Status CheckArtefacts(const ArtefactOptions& a) {
  const auto bad = [](const char* field) {
    return absl::InvalidArgumentError(absl::StrCat("artefacts.", field, ": out of range"));
  };
  if (!(std::isfinite(a.coating.amplitude_m) && std::abs(a.coating.amplitude_m) <= 1.0)) {
    return bad("coating.amplitude_m");
  }
  if (!(a.bottom_corners.radius_px >= 0.0 && a.bottom_corners.min_factor > 0.0 &&
        a.bottom_corners.min_factor <= a.bottom_corners.max_factor &&
        a.bottom_corners.max_factor <= 1.0)) {
    return bad("bottom_corners");
  }
  const auto& d = a.dark_patches;
  if (!(d.cell_m > 0.0 && d.probability >= 0.0 && d.probability <= 1.0 && d.min_radius_m >= 0.0 &&
        d.min_radius_m <= d.max_radius_m && d.max_radius_m <= 0.5 * d.cell_m && d.albedo > 0.0 &&
        d.albedo <= 1.0 && d.shortening_m >= 0.0 && std::isfinite(d.shortening_m))) {
    return bad("dark_patches");
  }
  const auto& m = a.mixed_pixels;
  if (!(m.min_jump_m > 0.0 && m.min_weight >= 0.0 && m.min_weight <= m.max_weight &&
        m.max_weight <= 1.0)) {
    return bad("mixed_pixels");
  }
  if (!(a.legs.geometry.radius_m > 0.0 && std::isfinite(a.legs.geometry.radius_m))) {
    return bad("legs.geometry.radius_m");
  }
  if (!(a.legs.foot_marker_radius_m >= 0.0 && a.legs.foot_marker_radius_m <= 1.0)) {
    return bad("legs.foot_marker_radius_m");
  }
  return absl::OkStatus();
}

}  // namespace

cv::Mat1b ArtefactMasks::Any() const {
  cv::Mat1b any;
  for (const cv::Mat1b* mask :
       {&coating, &bottom_corners, &dark_patches, &mixed_pixels, &beyond_ambiguity, &legs}) {
    if (mask->empty()) continue;
    if (any.empty()) {
      any = mask->clone();
    } else {
      any |= *mask;
    }
  }
  return any;
}

absl::Status ScannerSimOptions::Validate() const {
  LOCUS_RETURN_IF_ERROR(scanner.Validate());
  LOCUS_RETURN_IF_ERROR(conversion.Validate());
  LOCUS_RETURN_IF_ERROR(CheckFinite(range_noise_sigma_m, "range_noise_sigma_m", true));
  LOCUS_RETURN_IF_ERROR(CheckFinite(range_bias_m, "range_bias_m", false));
  LOCUS_RETURN_IF_ERROR(CheckFinite(sensor_temperature_c, "sensor_temperature_c", false));
  LOCUS_RETURN_IF_ERROR(CheckArtefacts(artefacts));
  if (!(std::isfinite(scene_errors.dark_bias_m) && std::abs(scene_errors.dark_bias_m) <= 1.0)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "scene_errors.dark_bias_m: must be within +-1 m, got ", scene_errors.dark_bias_m));
  }
  if (!(scene_errors.min_cos_incidence > 0.0 && scene_errors.min_cos_incidence <= 1.0)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "scene_errors.min_cos_incidence: must be in (0, 1], got ", scene_errors.min_cos_incidence));
  }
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
    : terrain_(&terrain), options_(std::move(options)), seed_(seed) {
  internal::CheckOk(options_.Validate(), "ScannerSimulator");
  const core::RangeConversion& conv = options_.conversion;
  max_range_m_ = std::min({options_.max_range_m, conv.ambiguity_interval_m,
                           conv.MetresFromCounts(core::kMaxCounts12Bit)});
  if (options_.artefacts.wrap.enabled) {
    // Beyond the interval the reading folds; a second fold is not simulated.
    max_range_m_ = std::min(options_.max_range_m, 2.0 * conv.ambiguity_interval_m - 1e-3);
  }
}

bool ScannerSimulator::InDarkPatch(double x_m, double y_m) const {
  const ArtefactOptions::DarkPatches& d = options_.artefacts.dark_patches;
  const double fx = std::floor(x_m / d.cell_m), fy = std::floor(y_m / d.cell_m);
  const uint64_t i = static_cast<uint64_t>(static_cast<int64_t>(fx));
  const uint64_t j = static_cast<uint64_t>(static_cast<int64_t>(fy));
  if (HashUniform(d.seed, i, j, 0) >= d.probability) return false;
  const double radius =
      d.min_radius_m + (d.max_radius_m - d.min_radius_m) * HashUniform(d.seed, i, j, 1);
  // The centre keeps the disc inside its cell.
  const double cx =
      (fx * d.cell_m) + radius + (d.cell_m - 2 * radius) * HashUniform(d.seed, i, j, 2);
  const double cy =
      (fy * d.cell_m) + radius + (d.cell_m - 2 * radius) * HashUniform(d.seed, i, j, 3);
  return (x_m - cx) * (x_m - cx) + (y_m - cy) * (y_m - cy) < radius * radius;
}

std::vector<ScannerSimulator::PixelHit> ScannerSimulator::CastFrame(
    const core::Pose3& sensor_in_world, const core::RobotState* robot,
    const core::Pose3* sensor_in_body) const {
  const ArtefactOptions& artefacts = options_.artefacts;
  const bool legs = artefacts.legs.enabled && robot != nullptr && sensor_in_body != nullptr;
  // The legs the geometry and the robot state both name.
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> legs_in_sensor;
  if (legs) {
    const core::Pose3 body_in_sensor = sensor_in_body->inverse();
    const std::size_t count =
        std::min(robot->legs.size(), artefacts.legs.geometry.hip_in_body_m.size());
    for (std::size_t i = 0; i < count; ++i) {
      legs_in_sensor.emplace_back(body_in_sensor * artefacts.legs.geometry.hip_in_body_m[i],
                                  body_in_sensor * robot->legs[i].foot_in_body_m);
    }
  }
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
      if (legs) {
        double nearest = range.value_or(std::numeric_limits<double>::infinity());
        const Eigen::Vector3d ray_sensor = scanner.RayForPixel(r, c);
        const double marker_radius = artefacts.legs.foot_marker_radius_m;
        for (const auto& [hip, foot] : legs_in_sensor) {
          const double t = RayCapsule(ray_sensor, hip, foot, artefacts.legs.geometry.radius_m);
          if (t > 0.0 && t < nearest) {
            nearest = t;
            hit.on_leg = true;
            hit.foot_marker = false;
          }
          const double marker =
              marker_radius > 0.0 ? RaySphere(ray_sensor, foot, marker_radius) : -1.0;
          if (marker > 0.0 && marker < nearest) {
            nearest = marker;
            hit.on_leg = true;
            hit.foot_marker = true;
          }
        }
        if (hit.on_leg) {
          hit.range_m = static_cast<float>(nearest);
          hit.cos_incidence = kLegCosIncidence;
          continue;
        }
      }
      if (!range.has_value()) continue;
      const Eigen::Vector3d p = origin + *range * dir;
      hit.range_m = static_cast<float>(*range);
      hit.cos_incidence = static_cast<float>(std::abs(terrain_->NormalAt(p.x(), p.y()).dot(dir)));
      hit.dark = artefacts.dark_patches.enabled && InDarkPatch(p.x(), p.y());
      if (options_.albedo) {
        hit.albedo = static_cast<float>(std::clamp(options_.albedo(p.x(), p.y()), 0.0, 1.0));
      }
    }
  }
  return hits;
}

double ScannerSimulator::NoiseSigmaM(const PixelHit& hit) const {
  const SceneRangeErrors& scene = options_.scene_errors;
  if (!scene.incidence_noise) return options_.range_noise_sigma_m;
  return options_.range_noise_sigma_m /
         std::max(static_cast<double>(hit.cos_incidence), scene.min_cos_incidence);
}

uint16_t ScannerSimulator::ReflectanceCounts(const PixelHit& hit) const {
  const double falloff = hit.range_m / kReflectanceFalloffRangeM;
  const double lambertian = kReflectanceFloorCounts +
                            kReflectanceSpanCounts * hit.cos_incidence / (1.0 + falloff * falloff);
  const double counts = hit.albedo * lambertian;
  return static_cast<uint16_t>(
      std::clamp(std::round(counts), 1.0, static_cast<double>(core::kMaxCounts12Bit)));
}

core::RangeFrame ScannerSimulator::Acquire(const core::RobotState& robot,
                                           const core::Pose3& sensor_in_body, std::string source_id,
                                           uint64_t frame_id, int64_t acquired_ns) const {
  return AcquireWithTruth(robot, sensor_in_body, std::move(source_id), frame_id, acquired_ns).frame;
}

cv::Mat1f ScannerSimulator::CoatingOffsets() const {
  const core::ScannerModel& scanner = options_.scanner;
  cv::Mat1f offsets = cv::Mat1f::zeros(scanner.rows, scanner.cols);
  if (!options_.artefacts.coating.enabled) return offsets;
  const double amplitude = options_.artefacts.coating.amplitude_m;
  for (int r = 0; r < scanner.rows; ++r) {
    const double v = (r + 0.5) / scanner.rows - 0.5;
    for (int c = 0; c < scanner.cols; ++c) {
      const double u = (c + 0.5) / scanner.cols - 0.5;
      // A smooth pattern of the coating's thickness: a tilt-and-ripple term
      // and a radial term, |offset| <= amplitude.
      const double ripple = std::sin(2.0 * std::numbers::pi * (1.3 * u + 0.2)) *
                            std::cos(2.0 * std::numbers::pi * 0.7 * v);
      const double radial = 2.0 * (u * u + v * v) - 0.5;
      offsets(r, c) = static_cast<float>(amplitude * (0.6 * ripple + 0.4 * radial));
    }
  }
  return offsets;
}

absl::Status ScannerSimulator::WriteCoatingCalibration(const std::string& path) const {
  return core::WriteRangeCorrectionTable(path, CoatingOffsets());
}

FrameWithTruth ScannerSimulator::AcquireWithTruth(const core::RobotState& robot,
                                                  const core::Pose3& sensor_in_body,
                                                  std::string source_id, uint64_t frame_id,
                                                  int64_t acquired_ns) const {
  FrameWithTruth out;
  core::RangeFrame& frame = out.frame;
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

  const ArtefactOptions& artefacts = options_.artefacts;
  const int rows = frame.scanner.rows, cols = frame.scanner.cols;
  std::vector<PixelHit> hits = CastFrame(frame.sensor_in_world, &robot, &sensor_in_body);
  out.true_range_m.create(rows, cols);
  ArtefactMasks& masks = out.masks;
  for (cv::Mat1b* mask : {&masks.coating, &masks.bottom_corners, &masks.dark_patches,
                          &masks.mixed_pixels, &masks.beyond_ambiguity, &masks.legs}) {
    *mask = cv::Mat1b::zeros(rows, cols);
  }
  // What the scanner would read before noise: the true range, shortened on
  // dark material.
  std::vector<double> reading(hits.size());
  std::vector<double> reflectance(hits.size(), 0.0);
  for (std::size_t i = 0; i < hits.size(); ++i) {
    const PixelHit& hit = hits[i];
    const int r = static_cast<int>(i) / cols, c = static_cast<int>(i) % cols;
    out.true_range_m(r, c) = hit.range_m;
    if (std::isnan(hit.range_m)) continue;
    reading[i] = hit.range_m;
    reflectance[i] = hit.foot_marker ? artefacts.legs.foot_marker_counts : ReflectanceCounts(hit);
    if (hit.on_leg) masks.legs(r, c) = 255;
    if (!hit.on_leg) reading[i] += (1.0 - hit.albedo) * options_.scene_errors.dark_bias_m;
    if (hit.dark) {
      reading[i] = std::max(0.05, reading[i] - artefacts.dark_patches.shortening_m);
      reflectance[i] *= artefacts.dark_patches.albedo;
      masks.dark_patches(r, c) = 255;
    }
  }
  internal::Random artefact_random(
      internal::DeriveSeed(internal::DeriveSeed(seed_, frame_id), kArtefactStream));
  if (artefacts.mixed_pixels.enabled) {
    const ArtefactOptions::MixedPixels& m = artefacts.mixed_pixels;
    const std::vector<double> unmixed = reading;
    const std::vector<double> unmixed_reflectance = reflectance;
    for (int r = 0; r < rows; ++r) {
      for (int c = 1; c < cols; ++c) {
        const std::size_t i = static_cast<std::size_t>(r) * cols + c;
        if (std::isnan(hits[i].range_m) || std::isnan(hits[i - 1].range_m)) continue;
        if (unmixed[i] - unmixed[i - 1] <= m.min_jump_m) continue;
        const double w = artefact_random.Uniform(m.min_weight, m.max_weight);
        reading[i] = w * unmixed[i - 1] + (1.0 - w) * unmixed[i];
        reflectance[i] = w * unmixed_reflectance[i - 1] + (1.0 - w) * unmixed_reflectance[i];
        masks.mixed_pixels(r, c) = 255;
      }
    }
  }
  const cv::Mat1f coating = CoatingOffsets();
  const double interval = frame.conversion.ambiguity_interval_m;
  frame.range_counts.assign(hits.size(), 0);
  frame.reflectance.assign(hits.size(), 0);
  internal::Random noise(internal::DeriveSeed(seed_, frame_id));
  for (std::size_t i = 0; i < hits.size(); ++i) {
    // One draw per pixel, hit or not, so a pixel's noise does not depend on
    // what the other pixels see.
    const double draw = noise.Gaussian();
    if (std::isnan(hits[i].range_m)) continue;
    const double error = options_.range_bias_m + NoiseSigmaM(hits[i]) * draw;
    const int r = static_cast<int>(i) / cols, c = static_cast<int>(i) % cols;
    double measured = reading[i];
    if (artefacts.bottom_corners.enabled &&
        core::InBottomCorner(r, c, rows, cols, artefacts.bottom_corners.radius_px)) {
      measured *= artefact_random.Uniform(artefacts.bottom_corners.min_factor,
                                          artefacts.bottom_corners.max_factor);
      masks.bottom_corners(r, c) = 255;
    }
    if (artefacts.coating.enabled) {
      measured += coating(r, c);
      if (std::abs(coating(r, c)) >= 0.005) masks.coating(r, c) = 255;
    }
    measured += error;
    if (artefacts.wrap.enabled && measured >= interval) {
      measured -= interval;
      masks.beyond_ambiguity(r, c) = 255;
    }
    frame.range_counts[i] = frame.conversion.CountsFromMetres(measured);
    frame.reflectance[i] = static_cast<uint16_t>(
        std::clamp(std::round(reflectance[i]), 1.0, static_cast<double>(core::kMaxCounts12Bit)));
  }
  return out;
}

std::vector<float> ScannerSimulator::TrueRangeImage(const core::Pose3& sensor_in_world) const {
  const std::vector<PixelHit> hits = CastFrame(sensor_in_world);
  std::vector<float> ranges(hits.size());
  std::transform(hits.begin(), hits.end(), ranges.begin(),
                 [](const PixelHit& hit) { return hit.range_m; });
  return ranges;
}

}  // namespace locus::sim
