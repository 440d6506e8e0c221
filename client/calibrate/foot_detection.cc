#include "client/calibrate/foot_detection.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "opencv2/imgproc.hpp"

namespace locus::calibrate {
namespace {

// A candidate blob: its pixels and the circle enclosing them (image
// coordinates, x = col).
struct Blob {
  std::vector<cv::Point> pixels;
  cv::Point2f centre;
  float radius_px = 0.0f;
};

// The largest blob of at least min_pixels bright pixels that fills enough of
// its enclosing circle: a round marker, even with a strip of it hidden by
// the leg in front (the enclosing circle is the marker's outline while most
// of its rim shows, where a centroid would move away from the strip).
std::optional<Blob> PickBlob(const cv::Mat& labels, int count, const FootDetectorOptions& options) {
  std::vector<Blob> blobs(count);
  for (int r = 0; r < labels.rows; ++r) {
    for (int c = 0; c < labels.cols; ++c) {
      const int label = labels.at<int>(r, c);
      if (label > 0) blobs[label].pixels.emplace_back(c, r);
    }
  }
  std::optional<Blob> best;
  for (Blob& blob : blobs) {
    if (static_cast<int>(blob.pixels.size()) < options.min_pixels) continue;
    cv::minEnclosingCircle(blob.pixels, blob.centre, blob.radius_px);
    // Pixel centres span radius - 0.5 of a disc of radius_px + 0.5.
    const double disc = std::numbers::pi * std::pow(blob.radius_px + 0.5, 2);
    if (blob.pixels.size() / disc < options.min_compactness) continue;
    if (!best.has_value() || blob.pixels.size() > best->pixels.size()) best = std::move(blob);
  }
  return best;
}

// The trimmed mean of `values` (sorted in place).
double TrimmedMean(std::vector<double>& values, double trim_fraction) {
  std::sort(values.begin(), values.end());
  const std::size_t trim = static_cast<std::size_t>(trim_fraction * values.size());
  double sum = 0.0;
  for (std::size_t i = trim; i < values.size() - trim; ++i) sum += values[i];
  return sum / (values.size() - 2 * trim);
}

}  // namespace

absl::StatusOr<FootDetection> DetectFoot(const core::RangeFrame& frame,
                                         const FootDetectorOptions& options) {
  const core::ScannerModel& scanner = frame.scanner;
  const std::size_t pixels = static_cast<std::size_t>(scanner.rows) * scanner.cols;
  if (frame.reflectance.size() != pixels || frame.range_counts.size() != pixels) {
    return absl::InvalidArgumentError("frame: its samples do not match its scanner's size");
  }
  cv::Mat1b bright(scanner.rows, scanner.cols);
  for (int r = 0; r < scanner.rows; ++r) {
    for (int c = 0; c < scanner.cols; ++c) {
      bright(r, c) = frame.reflectance[static_cast<std::size_t>(r) * scanner.cols + c] >=
                             options.min_reflectance_counts
                         ? 255
                         : 0;
    }
  }
  cv::Mat labels;
  const int count = cv::connectedComponents(bright, labels, 8, CV_32S);
  const std::optional<Blob> blob = PickBlob(labels, count, options);
  if (!blob.has_value()) {
    return absl::NotFoundError("no bright, compact blob in the reflectance image");
  }
  FootDetection detection;
  detection.pixel = {blob->centre.x, blob->centre.y};
  detection.blob_pixels = static_cast<int>(blob->pixels.size());
  const Eigen::Vector3d centre_ray = scanner.RayThrough(blob->centre.y, blob->centre.x);
  std::vector<double> ranges;
  std::vector<Eigen::Vector3d> rays;
  for (const cv::Point& p : blob->pixels) {
    ranges.push_back(frame.conversion.MetresFromCounts(
        frame.range_counts[static_cast<std::size_t>(p.y) * scanner.cols + p.x]));
    rays.push_back(scanner.RayForPixel(p.y, p.x));
  }
  std::vector<double> sorted = ranges;
  const double surface_range_m = TrimmedMean(sorted, options.range_trim_fraction);
  // Each pixel sees the sphere's surface sqrt(r^2 - rho^2) in front of the
  // centre's depth, rho its distance across the ray from the centre's.
  const double r = options.marker_radius_m;
  std::vector<double> centre_ranges;
  for (std::size_t i = 0; i < ranges.size(); ++i) {
    const double rho = surface_range_m * std::acos(std::clamp(rays[i].dot(centre_ray), -1.0, 1.0));
    centre_ranges.push_back(ranges[i] + std::sqrt(std::max(r * r - rho * rho, 0.0)));
  }
  detection.marker_in_sensor_m =
      TrimmedMean(centre_ranges, options.range_trim_fraction) * centre_ray;
  return detection;
}

}  // namespace locus::calibrate
