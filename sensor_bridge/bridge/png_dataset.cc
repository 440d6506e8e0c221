#include "sensor_bridge/bridge/png_dataset.h"

#include <filesystem>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "core/pose.h"
#include "opencv2/core.hpp"
#include "opencv2/imgcodecs.hpp"
#include "proto/conversions.h"

namespace locus::bridge {
namespace {

// Column indices of PngDatasetColumns().
enum Column {
  kFrameId,
  kAcquiredNs,
  kRangePng,
  kReflectancePng,
  kBodyX,
  kBodyY,
  kBodyZ,
  kBodyQw,
  kBodyQx,
  kBodyQy,
  kBodyQz,
  kSensorX,
  kSensorY,
  kSensorZ,
  kSensorQw,
  kSensorQx,
  kSensorQy,
  kSensorQz,
  kRangeOffset,
  kRangeScale,
  kAmbiguity,
  kRangeStddev,
  kAzimuthFov,
  kElevationFov,
  kTemperature,
  kFixedColumns
};

// The fields of one line, each parsed as a number on request.
class Fields {
 public:
  Fields(std::vector<std::string> fields, std::string where)
      : fields_(std::move(fields)), where_(std::move(where)) {}

  std::size_t size() const { return fields_.size(); }
  const std::string& Text(std::size_t i) const { return fields_[i]; }

  absl::StatusOr<double> Number(std::size_t i, const std::string& column) const {
    double value = 0.0;
    if (!absl::SimpleAtod(fields_[i], &value)) return Bad(i, column, "is not a number");
    return value;
  }
  template <typename Int>
  absl::StatusOr<Int> Integer(std::size_t i, const std::string& column) const {
    Int value = 0;
    if (!absl::SimpleAtoi(fields_[i], &value)) return Bad(i, column, "is not an integer");
    return value;
  }
  absl::Status Bad(std::size_t i, const std::string& column, absl::string_view what) const {
    return absl::InvalidArgumentError(
        absl::StrCat(where_, ": column ", column, ": \"", fields_[i], "\" ", what));
  }

 private:
  std::vector<std::string> fields_;
  std::string where_;
};

std::string LegColumn(int leg, absl::string_view what) {
  return absl::StrCat("leg", leg, "_", what);
}

// Reads numbers [first, first + n) of the line into `out`.
absl::Status Numbers(const Fields& fields, int first, int n, double* out) {
  for (int i = 0; i < n; ++i) {
    absl::StatusOr<double> v = fields.Number(first + i, PngDatasetColumns()[first + i]);
    if (!v.ok()) return v.status();
    out[i] = *v;
  }
  return absl::OkStatus();
}

void SetPose(const double* p, v1::Pose* pose) {
  pose->mutable_translation_m()->set_x(p[0]);
  pose->mutable_translation_m()->set_y(p[1]);
  pose->mutable_translation_m()->set_z(p[2]);
  pose->mutable_rotation()->set_w(p[3]);
  pose->mutable_rotation()->set_x(p[4]);
  pose->mutable_rotation()->set_y(p[5]);
  pose->mutable_rotation()->set_z(p[6]);
}

// A 16-bit single-channel PNG, row 0 at the top, as little-endian uint16
// bytes (the wire's layout).
absl::StatusOr<cv::Mat1w> ReadImage(const std::string& path, const std::string& where) {
  const cv::Mat image = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (image.empty()) return absl::NotFoundError(absl::StrCat(where, ": cannot read ", path));
  if (image.type() != CV_16UC1) {
    return absl::InvalidArgumentError(
        absl::StrCat(where, ": ", path, " is not a 16-bit single-channel image (OpenCV type ",
                     image.type(), ")"));
  }
  for (int r = 0; r < image.rows; ++r) {
    for (int c = 0; c < image.cols; ++c) {
      if (image.at<uint16_t>(r, c) > core::kMaxCounts12Bit) {
        return absl::InvalidArgumentError(absl::StrCat(where, ": ", path, ": pixel (", r, ", ", c,
                                                       ") is ", image.at<uint16_t>(r, c),
                                                       ", above 12 bits (4095)"));
      }
    }
  }
  return cv::Mat1w(image);
}

std::string SamplesBytes(const cv::Mat1w& image) {
  std::string bytes;
  bytes.reserve(2 * image.total());
  for (int r = 0; r < image.rows; ++r) {
    for (int c = 0; c < image.cols; ++c) {
      const uint16_t v = image(r, c);
      bytes.push_back(static_cast<char>(v & 0xff));
      bytes.push_back(static_cast<char>(v >> 8));
    }
  }
  return bytes;
}

cv::Mat1w ImageOf(const std::vector<uint16_t>& samples, int rows, int cols) {
  cv::Mat1w image(rows, cols);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) image(r, c) = samples[static_cast<std::size_t>(r) * cols + c];
  }
  return image;
}

}  // namespace

const std::vector<std::string>& PngDatasetColumns() {
  static const std::vector<std::string> columns = {"frame_id",
                                                   "acquired_ns",
                                                   "range_png",
                                                   "reflectance_png",
                                                   "body_x_m",
                                                   "body_y_m",
                                                   "body_z_m",
                                                   "body_qw",
                                                   "body_qx",
                                                   "body_qy",
                                                   "body_qz",
                                                   "sensor_x_m",
                                                   "sensor_y_m",
                                                   "sensor_z_m",
                                                   "sensor_qw",
                                                   "sensor_qx",
                                                   "sensor_qy",
                                                   "sensor_qz",
                                                   "range_offset_m",
                                                   "range_scale_m_per_count",
                                                   "ambiguity_interval_m",
                                                   "range_stddev_m",
                                                   "azimuth_fov_rad",
                                                   "elevation_fov_rad",
                                                   "sensor_temperature_c"};
  return columns;
}

std::string PngDatasetHeader(int legs) {
  std::vector<std::string> columns = PngDatasetColumns();
  for (int leg = 0; leg < legs; ++leg) {
    for (const char* what : {"x_m", "y_m", "z_m", "contact"})
      columns.push_back(LegColumn(leg, what));
  }
  return absl::StrJoin(columns, ",");
}

absl::StatusOr<v1::Frame> ParsePngDatasetLine(const std::string& line, int legs,
                                              const std::string& dir, const std::string& where) {
  std::vector<std::string> parts = absl::StrSplit(line, ',');
  for (std::string& part : parts) absl::StripAsciiWhitespace(&part);
  const Fields fields(std::move(parts), where);
  const std::size_t expected = kFixedColumns + 4 * static_cast<std::size_t>(legs);
  if (fields.size() != expected) {
    return absl::InvalidArgumentError(
        absl::StrCat(where, ": ", fields.size(), " fields, the header has ", expected));
  }
  const std::vector<std::string>& names = PngDatasetColumns();
  v1::Frame frame;
  absl::StatusOr<uint64_t> id = fields.Integer<uint64_t>(kFrameId, names[kFrameId]);
  if (!id.ok()) return id.status();
  frame.set_frame_id(*id);
  absl::StatusOr<int64_t> acquired = fields.Integer<int64_t>(kAcquiredNs, names[kAcquiredNs]);
  if (!acquired.ok()) return acquired.status();
  frame.set_acquired_ns(*acquired);
  double body[7], sensor[7], conversion[4], fov[2], temperature;
  for (const auto& [first, n, out] :
       {std::tuple{int{kBodyX}, 7, body}, std::tuple{int{kSensorX}, 7, sensor},
        std::tuple{int{kRangeOffset}, 4, conversion}, std::tuple{int{kAzimuthFov}, 2, fov},
        std::tuple{int{kTemperature}, 1, &temperature}}) {
    if (absl::Status read = Numbers(fields, first, n, out); !read.ok()) return read;
  }
  SetPose(body, frame.mutable_robot()->mutable_body_in_world());
  SetPose(sensor, frame.mutable_sensor_in_body());
  // sensor_in_world = body_in_world * sensor_in_body, as the robot's poses
  // compose; a quaternion that is not a unit one is the server's to refuse.
  const auto pose = [](const double* p) {
    return core::PoseFromTranslationQuaternion(
        Eigen::Vector3d(p[0], p[1], p[2]), Eigen::Quaterniond(p[3], p[4], p[5], p[6]).normalized());
  };
  proto::PoseToProto(pose(body) * pose(sensor), frame.mutable_sensor_in_world());
  v1::RangeConversion* rc = frame.mutable_range_conversion();
  rc->set_offset_m(conversion[0]);
  rc->set_scale_m_per_count(conversion[1]);
  rc->set_ambiguity_interval_m(conversion[2]);
  rc->set_range_stddev_m(conversion[3]);
  frame.set_sensor_temperature_c(temperature);
  for (int leg = 0; leg < legs; ++leg) {
    double foot[3];
    const int first = kFixedColumns + 4 * leg;
    for (int i = 0; i < 3; ++i) {
      absl::StatusOr<double> v = fields.Number(first + i, LegColumn(leg, i == 0   ? "x_m"
                                                                         : i == 1 ? "y_m"
                                                                                  : "z_m"));
      if (!v.ok()) return v.status();
      foot[i] = *v;
    }
    const std::string& contact = fields.Text(first + 3);
    if (contact != "0" && contact != "1") {
      return fields.Bad(first + 3, LegColumn(leg, "contact"), "is not 0 or 1");
    }
    v1::LegState* wire = frame.mutable_robot()->add_legs();
    wire->mutable_foot_in_body_m()->set_x(foot[0]);
    wire->mutable_foot_in_body_m()->set_y(foot[1]);
    wire->mutable_foot_in_body_m()->set_z(foot[2]);
    wire->set_in_contact(contact == "1");
  }
  const std::string range_path = (std::filesystem::path(dir) / fields.Text(kRangePng)).string();
  const std::string reflectance_path =
      (std::filesystem::path(dir) / fields.Text(kReflectancePng)).string();
  absl::StatusOr<cv::Mat1w> range = ReadImage(range_path, where);
  if (!range.ok()) return range.status();
  absl::StatusOr<cv::Mat1w> reflectance = ReadImage(reflectance_path, where);
  if (!reflectance.ok()) return reflectance.status();
  if (range->size() != reflectance->size()) {
    return absl::InvalidArgumentError(absl::StrCat(where, ": ", range_path, " is ", range->rows,
                                                   " x ", range->cols, ", ", reflectance_path, " ",
                                                   reflectance->rows, " x ", reflectance->cols));
  }
  frame.mutable_scanner()->set_rows(range->rows);
  frame.mutable_scanner()->set_cols(range->cols);
  frame.mutable_scanner()->set_azimuth_fov_rad(fov[0]);
  frame.mutable_scanner()->set_elevation_fov_rad(fov[1]);
  frame.set_range_counts(SamplesBytes(*range));
  frame.set_reflectance(SamplesBytes(*reflectance));
  return frame;
}

absl::StatusOr<std::unique_ptr<PngDatasetWriter>> PngDatasetWriter::Create(const std::string& dir,
                                                                           int legs) {
  std::error_code error;
  for (const char* sub : {"range", "reflectance"}) {
    std::filesystem::create_directories(std::filesystem::path(dir) / sub, error);
  }
  const std::string path = (std::filesystem::path(dir) / kPngDatasetPoseFile).string();
  std::ofstream csv(path, std::ios::trunc);
  csv << PngDatasetHeader(legs) << "\n";
  csv.flush();
  if (error || !csv) return absl::UnavailableError(absl::StrCat(path, ": cannot be written"));
  return std::unique_ptr<PngDatasetWriter>(new PngDatasetWriter(dir, legs, std::move(csv)));
}

PngDatasetWriter::PngDatasetWriter(std::string dir, int legs, std::ofstream csv)
    : dir_(std::move(dir)), legs_(legs), csv_(std::move(csv)) {}

absl::Status PngDatasetWriter::Append(const core::RangeFrame& frame) {
  if (static_cast<int>(frame.robot.legs.size()) != legs_) {
    return absl::InvalidArgumentError(absl::StrCat(
        "frame ", frame.frame_id, " has ", frame.robot.legs.size(), " legs, the set ", legs_));
  }
  const std::string name = absl::StrFormat("%06d.png", frame.frame_id);
  const int rows = frame.scanner.rows, cols = frame.scanner.cols;
  for (const auto& [sub, samples] :
       {std::pair{"range", &frame.range_counts}, std::pair{"reflectance", &frame.reflectance}}) {
    const std::string path = (std::filesystem::path(dir_) / sub / name).string();
    if (!cv::imwrite(path, ImageOf(*samples, rows, cols))) {
      return absl::UnavailableError(absl::StrCat(path, ": cannot be written"));
    }
  }
  // The poses as the wire carries them (a canonical unit quaternion).
  v1::Pose body, sensor;
  proto::PoseToProto(frame.robot.body_in_world, &body);
  proto::PoseToProto(frame.sensor_in_body, &sensor);
  const auto g = [](double v) { return absl::StrFormat("%.17g", v); };
  std::vector<std::string> fields = {absl::StrCat(frame.frame_id), absl::StrCat(frame.acquired_ns),
                                     "range/" + name, "reflectance/" + name};
  for (const v1::Pose* pose : {&body, &sensor}) {
    for (double v :
         {pose->translation_m().x(), pose->translation_m().y(), pose->translation_m().z(),
          pose->rotation().w(), pose->rotation().x(), pose->rotation().y(), pose->rotation().z()}) {
      fields.push_back(g(v));
    }
  }
  for (double v : {frame.conversion.offset_m, frame.conversion.scale_m_per_count,
                   frame.conversion.ambiguity_interval_m, frame.conversion.range_stddev_m,
                   frame.scanner.azimuth_fov_rad, frame.scanner.elevation_fov_rad,
                   frame.sensor_temperature_c}) {
    fields.push_back(g(v));
  }
  for (const core::LegState& leg : frame.robot.legs) {
    for (int i = 0; i < 3; ++i) fields.push_back(g(leg.foot_in_body_m[i]));
    fields.push_back(leg.in_contact ? "1" : "0");
  }
  csv_ << absl::StrJoin(fields, ",") << "\n";
  csv_.flush();
  if (!csv_)
    return absl::UnavailableError(
        absl::StrCat(dir_, "/", kPngDatasetPoseFile, ": cannot be written"));
  return absl::OkStatus();
}

}  // namespace locus::bridge
