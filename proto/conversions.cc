#include "proto/conversions.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/field_error.h"
#include "core/polygon.h"
#include "core/scanner_model.h"
#include "core/status_macros.h"

namespace locus::proto {
namespace {

static_assert(std::endian::native == std::endian::little || std::endian::native == std::endian::big,
              "mixed-endian hosts are not supported");
static_assert(sizeof(float) == 4 && std::numeric_limits<float>::is_iec559,
              "the wire carries IEEE-754 binary32 floats");

// Largest image or grid edge the decoders accept before computing byte
// counts (the real limits are checked by core; this only prevents overflow).
// Abseil 20220623 (Debian) has its own string_view, not std::string_view.
absl::string_view Sv(std::string_view s) { return absl::string_view(s.data(), s.size()); }

constexpr uint64_t kMaxDecodedElements = uint64_t{1} << 36;

// A quaternion whose norm is this close to 1 is normalised; others refused.
constexpr double kQuaternionNormTolerance = 1e-3;

// --- Little-endian packing -------------------------------------------------

template <typename T>
T ByteSwap(T value) {
  static_assert(std::is_unsigned_v<T>);
  T out = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) {
    out = static_cast<T>((out << 8) | ((value >> (8 * i)) & 0xFF));
  }
  return out;
}

// Appends `values` to `out` as little-endian words.
template <typename T>
void PackLittleEndian(const std::vector<T>& values, std::string* out) {
  static_assert(std::is_trivially_copyable_v<T>);
  out->resize(values.size() * sizeof(T));
  if (values.empty()) return;
  if constexpr (std::endian::native == std::endian::little || sizeof(T) == 1) {
    std::memcpy(out->data(), values.data(), values.size() * sizeof(T));
  } else {
    using U = std::conditional_t<sizeof(T) == 2, uint16_t, uint32_t>;
    static_assert(sizeof(U) == sizeof(T));
    for (std::size_t i = 0; i < values.size(); ++i) {
      const U swapped = ByteSwap(std::bit_cast<U>(values[i]));
      std::memcpy(out->data() + i * sizeof(T), &swapped, sizeof(T));
    }
  }
}

// Decodes `bytes` (exactly count * sizeof(T) long; checked by the caller).
template <typename T>
std::vector<T> UnpackLittleEndian(const std::string& bytes, std::size_t count) {
  static_assert(std::is_trivially_copyable_v<T>);
  std::vector<T> values(count);
  if (count == 0) return values;
  if constexpr (std::endian::native == std::endian::little || sizeof(T) == 1) {
    std::memcpy(values.data(), bytes.data(), count * sizeof(T));
  } else {
    using U = std::conditional_t<sizeof(T) == 2, uint16_t, uint32_t>;
    static_assert(sizeof(U) == sizeof(T));
    for (std::size_t i = 0; i < count; ++i) {
      U word;
      std::memcpy(&word, bytes.data() + i * sizeof(T), sizeof(T));
      values[i] = std::bit_cast<T>(ByteSwap(word));
    }
  }
  return values;
}

// INVALID_ARGUMENT naming `field` unless `bytes` holds exactly
// element_size * rows * cols bytes.
absl::Status CheckPackedLength(const std::string& bytes, std::size_t element_size, uint64_t rows,
                               uint64_t cols, std::string_view field) {
  const uint64_t expected = element_size * rows * cols;
  if (bytes.size() != expected) {
    return core::FieldError(
        Sv(field), absl::StrCat("expected ", expected, " bytes (", element_size, " x ", rows, " x ",
                                cols, "), got ", bytes.size()));
  }
  return absl::OkStatus();
}

absl::StatusOr<int> ToInt(uint64_t value, std::string_view field) {
  if (value > static_cast<uint64_t>(std::numeric_limits<int>::max())) {
    return core::FieldError(Sv(field), absl::StrCat(value, " is too large"));
  }
  return static_cast<int>(value);
}

// --- Small geometry --------------------------------------------------------

absl::StatusOr<Eigen::Vector3d> Vector3FromProto(const v1::Vector3& v, std::string_view field) {
  const Eigen::Vector3d out(v.x(), v.y(), v.z());
  if (!out.allFinite()) {
    return core::FieldError(Sv(field), "not finite");
  }
  return out;
}

void Vector3ToProto(const Eigen::Vector3d& v, v1::Vector3* out) {
  out->set_x(v.x());
  out->set_y(v.y());
  out->set_z(v.z());
}

// OK for an empty source_id (every source) or a valid one.
absl::Status OptionalSourceId(const std::string& source_id) {
  if (source_id.empty()) return absl::OkStatus();
  return core::ValidateSourceId(source_id, "source_id");
}

// The pose in message `field`, which must be present.
absl::StatusOr<core::Pose3> RequiredPose(bool present, const v1::Pose& pose,
                                         std::string_view field) {
  if (!present) return core::FieldError(Sv(field), "must be set");
  return PoseFromProto(pose, field);
}

}  // namespace

// --- Poses -----------------------------------------------------------------

absl::StatusOr<core::Pose3> PoseFromProto(const v1::Pose& pose, std::string_view field) {
  LOCUS_ASSIGN_OR_RETURN(
      const Eigen::Vector3d translation,
      Vector3FromProto(pose.translation_m(), absl::StrCat(Sv(field), ".translation_m")));
  const v1::Quaternion& q = pose.rotation();
  const Eigen::Quaterniond rotation(q.w(), q.x(), q.y(), q.z());
  if (!rotation.coeffs().allFinite()) {
    return core::FieldError(absl::StrCat(Sv(field), ".rotation"), "not finite");
  }
  const double norm = rotation.norm();
  if (norm == 0.0) {
    return core::FieldError(absl::StrCat(Sv(field), ".rotation"),
                            "all-zero quaternion (unset); a unit quaternion is required");
  }
  if (std::abs(norm - 1.0) > kQuaternionNormTolerance) {
    return core::FieldError(absl::StrCat(Sv(field), ".rotation"),
                            absl::StrCat("quaternion norm is ", norm, ", must be within ",
                                         kQuaternionNormTolerance, " of 1"));
  }
  return core::PoseFromTranslationQuaternion(translation, rotation.normalized());
}

void PoseToProto(const core::Pose3& pose, v1::Pose* out) {
  Vector3ToProto(pose.translation(), out->mutable_translation_m());
  Eigen::Quaterniond q(pose.linear());
  q.normalize();
  // One canonical sign (w >= 0) so equal rotations encode equally.
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  v1::Quaternion* r = out->mutable_rotation();
  r->set_w(q.w());
  r->set_x(q.x());
  r->set_y(q.y());
  r->set_z(q.z());
}

// --- Frames ----------------------------------------------------------------

absl::StatusOr<core::RangeFrame> FrameFromProto(const v1::Frame& frame) {
  core::RangeFrame out;
  out.source_id = frame.source_id();
  out.frame_id = frame.frame_id();
  out.acquired_ns = frame.acquired_ns();

  if (!frame.has_scanner()) return core::FieldError("scanner", "must be set");
  LOCUS_ASSIGN_OR_RETURN(out.scanner.rows, ToInt(frame.scanner().rows(), "scanner.rows"));
  LOCUS_ASSIGN_OR_RETURN(out.scanner.cols, ToInt(frame.scanner().cols(), "scanner.cols"));
  out.scanner.azimuth_fov_rad = frame.scanner().azimuth_fov_rad();
  out.scanner.elevation_fov_rad = frame.scanner().elevation_fov_rad();
  LOCUS_RETURN_IF_ERROR(out.scanner.Validate());

  if (!frame.has_range_conversion()) {
    return core::FieldError("range_conversion", "must be set");
  }
  const v1::RangeConversion& rc = frame.range_conversion();
  out.conversion.offset_m = rc.offset_m();
  out.conversion.scale_m_per_count = rc.scale_m_per_count();
  out.conversion.ambiguity_interval_m = rc.ambiguity_interval_m();
  out.conversion.range_stddev_m = rc.range_stddev_m();

  const uint64_t rows = frame.scanner().rows();
  const uint64_t cols = frame.scanner().cols();
  const std::size_t pixels = static_cast<std::size_t>(rows * cols);
  LOCUS_RETURN_IF_ERROR(
      CheckPackedLength(frame.range_counts(), sizeof(uint16_t), rows, cols, "range_counts"));
  LOCUS_RETURN_IF_ERROR(
      CheckPackedLength(frame.reflectance(), sizeof(uint16_t), rows, cols, "reflectance"));
  out.range_counts = UnpackLittleEndian<uint16_t>(frame.range_counts(), pixels);
  out.reflectance = UnpackLittleEndian<uint16_t>(frame.reflectance(), pixels);

  if (!frame.has_robot()) return core::FieldError("robot", "must be set");
  LOCUS_ASSIGN_OR_RETURN(out.robot.body_in_world,
                         RequiredPose(frame.robot().has_body_in_world(),
                                      frame.robot().body_in_world(), "robot.body_in_world"));
  if (frame.robot().legs_size() > core::kMaxLegCount) {
    return core::FieldError(
        "robot.legs",
        absl::StrCat("at most ", core::kMaxLegCount, " entries, got ", frame.robot().legs_size()));
  }
  out.robot.legs.resize(static_cast<std::size_t>(frame.robot().legs_size()));
  for (int i = 0; i < frame.robot().legs_size(); ++i) {
    const v1::LegState& leg = frame.robot().legs(i);
    core::LegState& decoded = out.robot.legs[static_cast<std::size_t>(i)];
    LOCUS_ASSIGN_OR_RETURN(
        decoded.foot_in_body_m,
        Vector3FromProto(leg.foot_in_body_m(), absl::StrCat("robot.legs[", i, "].foot_in_body_m")));
    decoded.in_contact = leg.in_contact();
    LOCUS_ASSIGN_OR_RETURN(
        decoded.hip_in_body_m,
        Vector3FromProto(leg.hip_in_body_m(), absl::StrCat("robot.legs[", i, "].hip_in_body_m")));
    decoded.radius_m = leg.radius_m();
  }

  LOCUS_ASSIGN_OR_RETURN(
      out.sensor_in_body,
      RequiredPose(frame.has_sensor_in_body(), frame.sensor_in_body(), "sensor_in_body"));
  LOCUS_ASSIGN_OR_RETURN(
      out.sensor_in_world,
      RequiredPose(frame.has_sensor_in_world(), frame.sensor_in_world(), "sensor_in_world"));
  out.sensor_temperature_c = frame.sensor_temperature_c();

  LOCUS_RETURN_IF_ERROR(core::ValidateNewFrame(out));
  return out;
}

void FrameToProto(const core::RangeFrame& frame, v1::Frame* out) {
  out->Clear();
  out->set_source_id(frame.source_id);
  out->set_frame_id(frame.frame_id);
  out->set_acquired_ns(frame.acquired_ns);

  v1::ScannerModel* scanner = out->mutable_scanner();
  scanner->set_rows(static_cast<uint32_t>(frame.scanner.rows));
  scanner->set_cols(static_cast<uint32_t>(frame.scanner.cols));
  scanner->set_azimuth_fov_rad(frame.scanner.azimuth_fov_rad);
  scanner->set_elevation_fov_rad(frame.scanner.elevation_fov_rad);

  v1::RangeConversion* rc = out->mutable_range_conversion();
  rc->set_offset_m(frame.conversion.offset_m);
  rc->set_scale_m_per_count(frame.conversion.scale_m_per_count);
  rc->set_ambiguity_interval_m(frame.conversion.ambiguity_interval_m);
  rc->set_range_stddev_m(frame.conversion.range_stddev_m);

  PackLittleEndian(frame.range_counts, out->mutable_range_counts());
  PackLittleEndian(frame.reflectance, out->mutable_reflectance());

  v1::RobotState* robot = out->mutable_robot();
  PoseToProto(frame.robot.body_in_world, robot->mutable_body_in_world());
  for (const core::LegState& leg : frame.robot.legs) {
    v1::LegState* wire = robot->add_legs();
    Vector3ToProto(leg.foot_in_body_m, wire->mutable_foot_in_body_m());
    wire->set_in_contact(leg.in_contact);
    // The hip whenever the tags hold one, so that a frame read back re-sends
    // as the very same frame.
    if (leg.has_geometry() || !leg.hip_in_body_m.isZero()) {
      Vector3ToProto(leg.hip_in_body_m, wire->mutable_hip_in_body_m());
      wire->set_radius_m(leg.radius_m);
    }
  }
  PoseToProto(frame.sensor_in_body, out->mutable_sensor_in_body());
  PoseToProto(frame.sensor_in_world, out->mutable_sensor_in_world());
  out->set_sensor_temperature_c(frame.sensor_temperature_c);
}

// --- Map requests ----------------------------------------------------------

absl::StatusOr<ParsedMapRequest> MapRequestFromProto(const v1::MapRequest& request) {
  ParsedMapRequest out;
  core::MapSpec& spec = out.spec;

  spec.polygon.vertices_m.reserve(request.polygon_size());
  for (const v1::Point2& p : request.polygon()) {
    spec.polygon.vertices_m.emplace_back(p.x_m(), p.y_m());
  }
  LOCUS_RETURN_IF_ERROR(core::ValidatePolygon(spec.polygon, "polygon"));

  spec.resolution_m = request.resolution_m();

  switch (request.reference_frame()) {
    case v1::REFERENCE_FRAME_UNSPECIFIED:
      return core::FieldError("reference_frame", "must be set");
    case v1::REFERENCE_FRAME_WORLD:
    case v1::REFERENCE_FRAME_BODY_CURRENT:  // the server fills map_in_world
      spec.map_in_world = core::Pose3::Identity();
      break;
    case v1::REFERENCE_FRAME_BODY_AT:
    case v1::REFERENCE_FRAME_CUSTOM: {
      if (!request.has_pose_in_world()) {
        return core::FieldError(
            "pose_in_world",
            absl::StrCat("must be set for ", v1::ReferenceFrame_Name(request.reference_frame())));
      }
      LOCUS_ASSIGN_OR_RETURN(spec.map_in_world,
                             PoseFromProto(request.pose_in_world(), "pose_in_world"));
      break;
    }
    default:
      return core::FieldError("reference_frame",
                              absl::StrCat("unknown value ", request.reference_frame()));
  }
  out.reference_frame = request.reference_frame();

  if (request.has_band()) {
    spec.band = core::ElevationBand{request.band().min_m(), request.band().max_m()};
  }

  LOCUS_ASSIGN_OR_RETURN(spec.max_images, ToInt(request.max_images(), "max_images"));

  switch (request.policy()) {
    case v1::MAP_POLICY_UNSPECIFIED:
    case v1::MAP_POLICY_NEWEST:
      out.policy = v1::MAP_POLICY_NEWEST;
      spec.policy = core::MapPolicy::kNewest;
      break;
    case v1::MAP_POLICY_FUSED:
      out.policy = v1::MAP_POLICY_FUSED;
      spec.policy = core::MapPolicy::kFused;
      break;
    default:
      return core::FieldError("policy", absl::StrCat("unknown value ", request.policy()));
  }
  LOCUS_RETURN_IF_ERROR(OptionalSourceId(request.source_id()));
  out.source_id = request.source_id();

  LOCUS_RETURN_IF_ERROR(core::ValidateMapSpec(spec));
  return out;
}

// --- Subimages -------------------------------------------------------------

absl::StatusOr<ParsedSubimageRequest> SubimageRequestFromProto(const v1::SubimageRequest& request) {
  ParsedSubimageRequest out;
  out.prism.polygon.vertices_m.reserve(request.polygon_world_size());
  for (const v1::Point2& p : request.polygon_world()) {
    out.prism.polygon.vertices_m.emplace_back(p.x_m(), p.y_m());
  }
  if (!request.has_band()) {
    return core::FieldError(
        "band", "must be set (world z, min_m < max_m): the region's prism needs a height");
  }
  out.prism.band = core::ElevationBand{request.band().min_m(), request.band().max_m()};
  LOCUS_RETURN_IF_ERROR(core::ValidateRegionPrism(out.prism, "polygon_world", "band"));
  LOCUS_ASSIGN_OR_RETURN(out.max_images, ToInt(request.max_images(), "max_images"));
  LOCUS_RETURN_IF_ERROR(OptionalSourceId(request.source_id()));
  out.source_id = request.source_id();
  return out;
}

void SubimageToProto(const core::PreprocessedFrame& frame, const core::PixelRect& rect,
                     v1::Subimage* out) {
  out->Clear();
  const core::RangeFrame& tags = frame.frame;
  out->set_source_id(tags.source_id);
  out->set_frame_id(tags.frame_id);
  out->set_acquired_ns(tags.acquired_ns);
  out->set_row_offset(static_cast<uint32_t>(rect.row_offset));
  out->set_col_offset(static_cast<uint32_t>(rect.col_offset));
  out->set_rows(static_cast<uint32_t>(rect.rows));
  out->set_cols(static_cast<uint32_t>(rect.cols));
  std::vector<float> range;
  std::vector<uint8_t> edges;
  range.reserve(static_cast<std::size_t>(rect.pixel_count()));
  edges.reserve(static_cast<std::size_t>(rect.pixel_count()));
  for (int r = rect.row_offset; r < rect.row_offset + rect.rows; ++r) {
    const float* range_row = frame.range_m[r];
    const uint8_t* edge_row = frame.edges[r];
    range.insert(range.end(), range_row + rect.col_offset, range_row + rect.col_offset + rect.cols);
    edges.insert(edges.end(), edge_row + rect.col_offset, edge_row + rect.col_offset + rect.cols);
  }
  PackLittleEndian(range, out->mutable_range_m());
  PackLittleEndian(edges, out->mutable_edges());
  PoseToProto(tags.sensor_in_world, out->mutable_sensor_in_world());
  out->set_range_stddev_m(tags.conversion.range_stddev_m);
  out->set_full_rows(static_cast<uint32_t>(tags.scanner.rows));
  out->set_full_cols(static_cast<uint32_t>(tags.scanner.cols));
  out->set_azimuth_fov_rad(tags.scanner.azimuth_fov_rad);
  out->set_elevation_fov_rad(tags.scanner.elevation_fov_rad);
}

absl::StatusOr<core::Subimage> SubimageFromProto(const v1::Subimage& subimage) {
  core::Subimage out;
  out.source_id = subimage.source_id();
  out.frame_id = subimage.frame_id();
  out.acquired_ns = subimage.acquired_ns();
  // Bounds first, so the int conversions below cannot overflow.
  if (subimage.full_rows() > 4096 || subimage.full_cols() > 4096) {
    return absl::InvalidArgumentError(absl::StrCat("full_rows: image ", subimage.full_rows(), " x ",
                                                   subimage.full_cols(), " is too large"));
  }
  out.scanner.rows = static_cast<int>(subimage.full_rows());
  out.scanner.cols = static_cast<int>(subimage.full_cols());
  out.scanner.azimuth_fov_rad = subimage.azimuth_fov_rad();
  out.scanner.elevation_fov_rad = subimage.elevation_fov_rad();
  if (absl::Status valid = out.scanner.Validate(); !valid.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "full_rows, full_cols, azimuth_fov_rad, elevation_fov_rad: ", valid.message()));
  }
  const uint64_t row_end = uint64_t{subimage.row_offset()} + subimage.rows();
  const uint64_t col_end = uint64_t{subimage.col_offset()} + subimage.cols();
  if (subimage.rows() == 0 || subimage.cols() == 0 || row_end > subimage.full_rows() ||
      col_end > subimage.full_cols()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "rows: rectangle ", subimage.rows(), " x ", subimage.cols(), " at (", subimage.row_offset(),
        ", ", subimage.col_offset(), ") is empty or leaves the ", subimage.full_rows(), " x ",
        subimage.full_cols(), " image"));
  }
  out.rect = core::PixelRect{static_cast<int>(subimage.row_offset()),
                             static_cast<int>(subimage.col_offset()),
                             static_cast<int>(subimage.rows()), static_cast<int>(subimage.cols())};
  LOCUS_RETURN_IF_ERROR(CheckPackedLength(subimage.range_m(), sizeof(float), subimage.rows(),
                                          subimage.cols(), "range_m"));
  LOCUS_RETURN_IF_ERROR(CheckPackedLength(subimage.edges(), sizeof(uint8_t), subimage.rows(),
                                          subimage.cols(), "edges"));
  LOCUS_ASSIGN_OR_RETURN(
      out.sensor_in_world,
      RequiredPose(subimage.has_sensor_in_world(), subimage.sensor_in_world(), "sensor_in_world"));
  if (!std::isfinite(subimage.range_stddev_m()) || subimage.range_stddev_m() < 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("range_stddev_m: must be finite and >= 0, got ", subimage.range_stddev_m()));
  }
  out.range_stddev_m = subimage.range_stddev_m();
  const std::size_t pixels = static_cast<std::size_t>(out.rect.pixel_count());
  const std::vector<float> range = UnpackLittleEndian<float>(subimage.range_m(), pixels);
  const std::vector<uint8_t> edges = UnpackLittleEndian<uint8_t>(subimage.edges(), pixels);
  out.range_m = cv::Mat1f(out.rect.rows, out.rect.cols);
  out.edges = cv::Mat1b(out.rect.rows, out.rect.cols);
  std::memcpy(out.range_m.data, range.data(), pixels * sizeof(float));
  std::memcpy(out.edges.data, edges.data(), pixels);
  return out;
}

// --- Elevation maps --------------------------------------------------------

void ElevationMapToProto(const core::ElevationMap& map, v1::ReferenceFrame reference_frame,
                         v1::ElevationMap* out) {
  out->Clear();
  out->set_rows(static_cast<uint32_t>(map.grid.rows));
  out->set_cols(static_cast<uint32_t>(map.grid.cols));
  out->mutable_origin_m()->set_x_m(map.grid.origin_m.x());
  out->mutable_origin_m()->set_y_m(map.grid.origin_m.y());
  out->set_resolution_m(map.grid.resolution_m);
  out->set_reference_frame(reference_frame);
  PoseToProto(map.map_in_world, out->mutable_map_in_world());
  PackLittleEndian(map.elevation_m, out->mutable_elevation_m());
  PackLittleEndian(map.upper_bound_m, out->mutable_upper_bound_m());
  PackLittleEndian(map.stddev_m, out->mutable_stddev_m());
  PackLittleEndian(map.label, out->mutable_label());

  v1::MapStatistics* stats = out->mutable_stats();
  stats->set_images_examined(static_cast<uint32_t>(map.stats.images_examined));
  stats->set_subimages_used(static_cast<uint32_t>(map.stats.subimages_used));
  stats->set_images_skipped(static_cast<uint32_t>(map.stats.images_skipped));
  stats->set_cells_unknown(static_cast<uint64_t>(map.stats.cells_unknown));
  stats->set_cells_occluded(static_cast<uint64_t>(map.stats.cells_occluded));
  stats->set_cells_known(static_cast<uint64_t>(map.stats.cells_known));
  stats->set_compute_ms(map.stats.compute_ms);
}

absl::StatusOr<core::ElevationMap> ElevationMapFromProto(const v1::ElevationMap& map) {
  core::ElevationMap out;
  const uint64_t rows = map.rows();
  const uint64_t cols = map.cols();
  if (rows * cols > kMaxDecodedElements) {
    return absl::InvalidArgumentError(
        absl::StrCat("rows: ", rows, " x ", cols, " cells is too large"));
  }
  LOCUS_ASSIGN_OR_RETURN(out.grid.rows, ToInt(rows, "rows"));
  LOCUS_ASSIGN_OR_RETURN(out.grid.cols, ToInt(cols, "cols"));
  out.grid.origin_m = Eigen::Vector2d(map.origin_m().x_m(), map.origin_m().y_m());
  if (!out.grid.origin_m.allFinite()) {
    return absl::InvalidArgumentError("origin_m: not finite");
  }
  if (!std::isfinite(map.resolution_m()) || map.resolution_m() <= 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("resolution_m: must be finite and > 0, got ", map.resolution_m()));
  }
  out.grid.resolution_m = map.resolution_m();
  LOCUS_ASSIGN_OR_RETURN(out.map_in_world,
                         RequiredPose(map.has_map_in_world(), map.map_in_world(), "map_in_world"));

  const std::size_t cells = static_cast<std::size_t>(rows * cols);
  LOCUS_RETURN_IF_ERROR(
      CheckPackedLength(map.elevation_m(), sizeof(float), rows, cols, "elevation_m"));
  LOCUS_RETURN_IF_ERROR(
      CheckPackedLength(map.upper_bound_m(), sizeof(float), rows, cols, "upper_bound_m"));
  LOCUS_RETURN_IF_ERROR(CheckPackedLength(map.stddev_m(), sizeof(float), rows, cols, "stddev_m"));
  LOCUS_RETURN_IF_ERROR(CheckPackedLength(map.label(), sizeof(uint8_t), rows, cols, "label"));
  out.elevation_m = UnpackLittleEndian<float>(map.elevation_m(), cells);
  out.upper_bound_m = UnpackLittleEndian<float>(map.upper_bound_m(), cells);
  out.stddev_m = UnpackLittleEndian<float>(map.stddev_m(), cells);
  out.label = UnpackLittleEndian<uint8_t>(map.label(), cells);
  for (std::size_t i = 0; i < cells; ++i) {
    if (out.label[i] > static_cast<uint8_t>(core::CellLabel::kKnown)) {
      return absl::InvalidArgumentError(absl::StrCat(
          "label: cell ", i, " has value ", static_cast<int>(out.label[i]), ", not a CellLabel"));
    }
  }

  const v1::MapStatistics& stats = map.stats();
  LOCUS_ASSIGN_OR_RETURN(out.stats.images_examined,
                         ToInt(stats.images_examined(), "stats.images_examined"));
  LOCUS_ASSIGN_OR_RETURN(out.stats.subimages_used,
                         ToInt(stats.subimages_used(), "stats.subimages_used"));
  LOCUS_ASSIGN_OR_RETURN(out.stats.images_skipped,
                         ToInt(stats.images_skipped(), "stats.images_skipped"));
  constexpr uint64_t kMaxInt64 = static_cast<uint64_t>(std::numeric_limits<int64_t>::max());
  if (stats.cells_unknown() > kMaxInt64 || stats.cells_occluded() > kMaxInt64 ||
      stats.cells_known() > kMaxInt64) {
    return absl::InvalidArgumentError("stats: cell count too large");
  }
  out.stats.cells_unknown = static_cast<int64_t>(stats.cells_unknown());
  out.stats.cells_occluded = static_cast<int64_t>(stats.cells_occluded());
  out.stats.cells_known = static_cast<int64_t>(stats.cells_known());
  out.stats.compute_ms = stats.compute_ms();
  return out;
}

}  // namespace locus::proto
