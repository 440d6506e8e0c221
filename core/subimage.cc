#include "core/subimage.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"
#include "core/status_macros.h"

namespace locus::core {
namespace {

// Points closer to the sensor's y-z plane than this are dropped before
// projecting (the projection is singular at the origin).
constexpr double kMinDepthM = 1e-6;
// Chord refinement stops here whatever the tolerance says.
constexpr int kMaxChordDepth = 14;

// Inside when normal . p >= offset (sensor frame).
struct HalfSpace {
  Eigen::Vector3d normal;
  double offset = 0.0;
};

// A convex polyhedral cone that contains every direction of the image with
// two pixels to spare beyond its border (ScannerModel::Cone, 2.5 pixels
// beyond the outermost pixel centres), so chords leaving the image cross
// its border before they are cut, and nothing behind the sensor. Azimuth
// limits are planes through the sensor's z axis, exactly. Elevation limits
// are cones; inside the azimuth wedge |a| <= A the horizontal distance is
// at most x / cos A, so |z| <= tan(E) x / cos(A) contains |elevation| <= E.
std::array<HalfSpace, 5> ClipCone(const ScannerModel& scanner) {
  constexpr double kMarginPx = 2.5;
  const ViewCone view = scanner.Cone(kMarginPx);
  const double sin_a = view.sin_half_azimuth, cos_a = view.cos_half_azimuth;
  const double k = view.tan_half_elevation / cos_a;
  return {{
      {Eigen::Vector3d(sin_a, -cos_a, 0.0), 0.0},    // azimuth <= a
      {Eigen::Vector3d(sin_a, cos_a, 0.0), 0.0},     // azimuth >= -a
      {Eigen::Vector3d(k, 0.0, -1.0), 0.0},          // z <= k x
      {Eigen::Vector3d(k, 0.0, 1.0), 0.0},           // z >= -k x
      {Eigen::Vector3d(1.0, 0.0, 0.0), kMinDepthM},  // in front
  }};
}

// Cuts the segment p0-p1 to the part inside every half-space; false when
// nothing is left.
bool ClipToCone(const std::array<HalfSpace, 5>& cone, Eigen::Vector3d* p0, Eigen::Vector3d* p1) {
  const Eigen::Vector3d d = *p1 - *p0;
  double t0 = 0.0, t1 = 1.0;
  for (const HalfSpace& h : cone) {
    const double f0 = h.normal.dot(*p0) - h.offset;
    const double fd = h.normal.dot(d);
    if (fd == 0.0) {
      if (f0 < 0.0) return false;
      continue;
    }
    const double t = -f0 / fd;
    if (fd > 0.0) {
      t0 = std::max(t0, t);
    } else {
      t1 = std::min(t1, t);
    }
    if (t0 > t1) return false;
  }
  const Eigen::Vector3d start = *p0;
  *p0 = start + t0 * d;
  *p1 = start + t1 * d;
  return true;
}

// Continuous image coordinates of the rectangle spanned by what was added.
struct Extent {
  double row_min = std::numeric_limits<double>::infinity();
  double row_max = -std::numeric_limits<double>::infinity();
  double col_min = std::numeric_limits<double>::infinity();
  double col_max = -std::numeric_limits<double>::infinity();

  bool empty() const { return !(row_min <= row_max); }
  void Add(double row, double col) {
    row_min = std::min(row_min, row);
    row_max = std::max(row_max, row);
    col_min = std::min(col_min, col);
    col_max = std::max(col_max, col);
  }
};

// Follows one prism edge (already inside the view cone) through the image
// and adds the parts of its chords that lie in the image.
class EdgeTracer {
 public:
  EdgeTracer(const ScannerModel& scanner, const SubimageOptions& options, Extent* extent)
      : scanner_(scanner),
        options_(options),
        extent_(extent),
        row_lo_(0.0),
        row_hi_(scanner.rows - 1.0),
        col_lo_(0.0),
        col_hi_(scanner.cols - 1.0) {}

  void Trace(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1) {
    const std::optional<PixelProjection> q0 = scanner_.Project(p0);
    const std::optional<PixelProjection> q1 = scanner_.Project(p1);
    if (!q0 || !q1) return;  // cannot happen inside the cone
    Refine(p0, *q0, p1, *q1, 0);
  }

 private:
  void Refine(const Eigen::Vector3d& p0, const PixelProjection& q0, const Eigen::Vector3d& p1,
              const PixelProjection& q1, int depth) {
    if (depth < kMaxChordDepth) {
      const Eigen::Vector3d pm = 0.5 * (p0 + p1);
      const std::optional<PixelProjection> qm = scanner_.Project(pm);
      if (qm) {
        const double dr = q1.row - q0.row, dc = q1.col - q0.col;
        const double length = std::hypot(dr, dc);
        // Distance of the curve's point from the chord's line.
        const double stray =
            length > 0.0 ? std::abs(dr * (qm->col - q0.col) - dc * (qm->row - q0.row)) / length
                         : std::hypot(qm->row - q0.row, qm->col - q0.col);
        if (length > options_.max_chord_px || stray > options_.curve_tolerance_px) {
          Refine(p0, q0, pm, *qm, depth + 1);
          Refine(pm, *qm, p1, q1, depth + 1);
          return;
        }
      }
    }
    AddChord(q0, q1);
  }

  // Liang-Barsky: the part of the chord inside the image, the span of its
  // pixel centres (ScannerModel::Contains): pixels are sampled there, and
  // interpolated between.
  void AddChord(const PixelProjection& q0, const PixelProjection& q1) {
    const double dr = q1.row - q0.row, dc = q1.col - q0.col;
    double t0 = 0.0, t1 = 1.0;
    const std::array<std::pair<double, double>, 4> limits = {{
        {-dr, q0.row - row_lo_},
        {dr, row_hi_ - q0.row},
        {-dc, q0.col - col_lo_},
        {dc, col_hi_ - q0.col},
    }};
    for (const auto& [p, q] : limits) {
      if (p == 0.0) {
        if (q < 0.0) return;
        continue;
      }
      const double t = q / p;
      if (p < 0.0) {
        t0 = std::max(t0, t);
      } else {
        t1 = std::min(t1, t);
      }
      if (t0 > t1) return;
    }
    extent_->Add(q0.row + t0 * dr, q0.col + t0 * dc);
    extent_->Add(q0.row + t1 * dr, q0.col + t1 * dc);
  }

  const ScannerModel& scanner_;
  const SubimageOptions& options_;
  Extent* const extent_;
  const double row_lo_, row_hi_, col_lo_, col_hi_;
};

// Whether the ray origin + t dir (t >= 0, region frame) meets the prism.
bool RayMeetsPrism(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                   const RegionPrism& prism) {
  double t_lo = 0.0, t_hi = std::numeric_limits<double>::infinity();
  if (std::abs(dir.z()) < 1e-15) {
    if (origin.z() < prism.band.min_m || origin.z() > prism.band.max_m) return false;
  } else {
    const double ta = (prism.band.min_m - origin.z()) / dir.z();
    const double tb = (prism.band.max_m - origin.z()) / dir.z();
    t_lo = std::max(0.0, std::min(ta, tb));
    t_hi = std::max(ta, tb);
    if (t_hi < t_lo) return false;
  }
  const Eigen::Vector2d o = origin.head<2>();
  const Eigen::Vector2d d = dir.head<2>();
  if (!std::isfinite(t_hi)) {
    // A horizontal ray inside the band: far enough to leave the polygon.
    double reach = 1.0;
    for (const Eigen::Vector2d& v : prism.polygon.vertices_m)
      reach = std::max(reach, (v - o).norm() + 1.0);
    t_hi = t_lo + reach / std::max(d.norm(), 1e-12);
  }
  return SegmentMeetsPolygon(o + t_lo * d, o + t_hi * d, prism.polygon);
}

}  // namespace

absl::Status ValidateRegionPrism(const RegionPrism& prism, absl::string_view polygon_field,
                                 absl::string_view band_field) {
  LOCUS_RETURN_IF_ERROR(ValidatePolygon(prism.polygon, polygon_field));
  LOCUS_RETURN_IF_ERROR(ValidateElevationBand(prism.band, band_field));
  return ValidatePose(prism.region_in_world, "region_in_world");
}

PixelRect SubimageRect(const ScannerModel& scanner, const Pose3& sensor_in_world,
                       const RegionPrism& prism, const SubimageOptions& options) {
  const Pose3 region_in_sensor = sensor_in_world.inverse() * prism.region_in_world;
  const std::array<HalfSpace, 5> cone = ClipCone(scanner);
  Extent extent;
  EdgeTracer tracer(scanner, options, &extent);

  // The prism's edges: bottom and top rings, and the vertical edges.
  const auto& v = prism.polygon.vertices_m;
  const auto corner = [&](std::size_t i, double z) {
    return region_in_sensor * Eigen::Vector3d(v[i].x(), v[i].y(), z);
  };
  const auto trace = [&](Eigen::Vector3d p0, Eigen::Vector3d p1) {
    if (ClipToCone(cone, &p0, &p1)) tracer.Trace(p0, p1);
  };
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::size_t j = (i + 1) % v.size();
    trace(corner(i, prism.band.min_m), corner(j, prism.band.min_m));
    trace(corner(i, prism.band.max_m), corner(j, prism.band.max_m));
    trace(corner(i, prism.band.min_m), corner(i, prism.band.max_m));
  }

  // An image corner inside the projection (the prism fills the view there)
  // bounds it too.
  const Pose3 sensor_in_region = region_in_sensor.inverse();
  const double last_row = scanner.rows - 1.0, last_col = scanner.cols - 1.0;
  const std::array<std::pair<double, double>, 4> corners = {
      {{0.0, 0.0}, {0.0, last_col}, {last_row, 0.0}, {last_row, last_col}}};
  for (const auto& [row, col] : corners) {
    const Eigen::Vector3d dir = sensor_in_region.linear() * scanner.RayThrough(row, col);
    if (RayMeetsPrism(sensor_in_region.translation(), dir, prism)) extent.Add(row, col);
  }
  if (extent.empty()) return {};

  // Whole pixels: every pixel a bilinear interpolation inside the
  // projection touches, then the margin, clipped to the image. In doubles
  // until clipped: a degenerate scanner can put the extent at infinity.
  const double margin = std::max(0, options.margin_px);
  const auto clip = [](double pixel, int last) {
    return static_cast<int>(std::clamp(pixel, -1.0, static_cast<double>(last) + 1.0));
  };
  const int row_first = std::max(0, clip(std::floor(extent.row_min) - margin, scanner.rows - 1));
  const int row_last =
      std::min(scanner.rows - 1, clip(std::ceil(extent.row_max) + margin, scanner.rows - 1));
  const int col_first = std::max(0, clip(std::floor(extent.col_min) - margin, scanner.cols - 1));
  const int col_last =
      std::min(scanner.cols - 1, clip(std::ceil(extent.col_max) + margin, scanner.cols - 1));
  if (row_first > row_last || col_first > col_last) return {};
  return PixelRect{row_first, col_first, row_last - row_first + 1, col_last - col_first + 1};
}

Subimage CutSubimage(const PreprocessedFrame& frame, const PixelRect& rect) {
  Subimage out;
  out.source_id = frame.frame.source_id;
  out.frame_id = frame.frame.frame_id;
  out.acquired_ns = frame.frame.acquired_ns;
  out.rect = rect;
  out.scanner = frame.frame.scanner;
  out.sensor_in_world = frame.frame.sensor_in_world;
  out.range_stddev_m = frame.frame.conversion.range_stddev_m;
  const cv::Rect roi(rect.col_offset, rect.row_offset, rect.cols, rect.rows);
  out.range_m = frame.range_m(roi).clone();
  out.edges = frame.edges(roi).clone();
  return out;
}

}  // namespace locus::core
