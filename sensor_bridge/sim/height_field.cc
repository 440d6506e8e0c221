#include "sensor_bridge/sim/height_field.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "absl/strings/str_cat.h"
#include "sensor_bridge/sim/internal/check.h"

namespace locus::sim {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr double kBisectionTolM = 1e-5;

// Continuous grid coordinate along one axis, clamped to [0, n-1], split into
// the lower sample index (at most n-2) and the fraction within its cell.
struct AxisCoord {
  int index = 0;
  double fraction = 0.0;
  bool clamped = false;
};

AxisCoord ToAxisCoord(double value_m, double origin_m, double resolution_m, int n) {
  const double u = (value_m - origin_m) / resolution_m;
  const double max_u = n - 1;
  AxisCoord out;
  double clamped_u = u;
  if (!(u > 0.0)) {  // also maps NaN to the border
    clamped_u = 0.0;
    out.clamped = u < 0.0 || std::isnan(u);
  } else if (u > max_u) {
    clamped_u = max_u;
    out.clamped = true;
  }
  out.index = std::min(static_cast<int>(clamped_u), n - 2);
  out.fraction = clamped_u - out.index;
  return out;
}

// Narrows [t0, t1] to the ray parameters with lo <= o + t d <= hi along one
// axis. False when the interval becomes empty.
bool ClipToSlab(double o, double d, double lo, double hi, double& t0, double& t1) {
  if (d == 0.0) return o >= lo && o <= hi;
  double ta = (lo - o) / d;
  double tb = (hi - o) / d;
  if (ta > tb) std::swap(ta, tb);
  t0 = std::max(t0, ta);
  t1 = std::min(t1, tb);
  return t0 <= t1;
}

// Narrows [t0, t1] to the ray parameters with o + t d <= hi.
bool ClipBelow(double o, double d, double hi, double& t0, double& t1) {
  if (d == 0.0) return o <= hi;
  const double t = (hi - o) / d;
  if (d > 0.0) {
    t1 = std::min(t1, t);
  } else {
    t0 = std::max(t0, t);
  }
  return t0 <= t1;
}

// One axis of the tile traversal (Amanatides & Woo): the current tile index,
// its step, the ray parameter at the next tile boundary and between
// boundaries.
struct TileAxisWalk {
  int index = 0;
  int step = 0;
  double t_next = kInfinity;
  double t_delta = kInfinity;
};

TileAxisWalk StartTileAxis(double o, double d, double t0, double grid_origin, double tile_m,
                           int tiles) {
  TileAxisWalk walk;
  const double u = (o + t0 * d - grid_origin) / tile_m;
  walk.index = std::clamp(static_cast<int>(std::floor(u)), 0, tiles - 1);
  if (d > 0.0) {
    walk.step = 1;
    walk.t_next = (grid_origin + (walk.index + 1) * tile_m - o) / d;
    walk.t_delta = tile_m / d;
  } else if (d < 0.0) {
    walk.step = -1;
    walk.t_next = (grid_origin + walk.index * tile_m - o) / d;
    walk.t_delta = -tile_m / d;
  }
  return walk;
}

}  // namespace

absl::StatusOr<HeightField> HeightField::Create(Eigen::Vector2d origin_m, double resolution_m,
                                                int rows, int cols, std::vector<float> heights_m) {
  if (!origin_m.allFinite()) {
    return absl::InvalidArgumentError("origin_m: must be finite");
  }
  if (!(std::isfinite(resolution_m) && resolution_m > 0.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("resolution_m: must be finite and > 0, got ", resolution_m));
  }
  if (rows < 2 || cols < 2) {
    return absl::InvalidArgumentError(
        absl::StrCat("rows, cols: must both be >= 2, got ", rows, " x ", cols));
  }
  const std::size_t expected = static_cast<std::size_t>(rows) * cols;
  if (heights_m.size() != expected) {
    return absl::InvalidArgumentError(absl::StrCat("heights_m: expected rows * cols = ", expected,
                                                   " samples, got ", heights_m.size()));
  }
  for (std::size_t i = 0; i < heights_m.size(); ++i) {
    if (!std::isfinite(heights_m[i])) {
      return absl::InvalidArgumentError(absl::StrCat("heights_m: sample ", i, " is not finite"));
    }
  }
  return HeightField(origin_m, resolution_m, rows, cols, std::move(heights_m));
}

HeightField::HeightField(Eigen::Vector2d origin_m, double resolution_m, int rows, int cols,
                         std::vector<float> heights_m)
    : origin_m_(origin_m),
      resolution_m_(resolution_m),
      rows_(rows),
      cols_(cols),
      heights_m_(std::move(heights_m)) {
  const bool valid = origin_m_.allFinite() && std::isfinite(resolution_m_) && resolution_m_ > 0.0 &&
                     rows_ >= 2 && cols_ >= 2 &&
                     heights_m_.size() == static_cast<std::size_t>(rows_) * cols_;
  internal::CheckOk(valid ? absl::OkStatus()
                          : absl::InvalidArgumentError("invalid grid (see HeightField::Create)"),
                    "HeightField");
  const auto [min_it, max_it] = std::minmax_element(heights_m_.begin(), heights_m_.end());
  internal::CheckOk(std::isfinite(*min_it) && std::isfinite(*max_it)
                        ? absl::OkStatus()
                        : absl::InvalidArgumentError("heights_m: a sample is not finite"),
                    "HeightField");
  min_height_m_ = *min_it;
  max_height_m_ = *max_it;
  BuildTiles();
}

HeightField HeightField::FromFunction(Eigen::Vector2d origin_m, double resolution_m, int rows,
                                      int cols,
                                      const std::function<double(double x, double y)>& height) {
  std::vector<float> heights(static_cast<std::size_t>(std::max(rows, 0)) * std::max(cols, 0));
  for (int r = 0; r < rows; ++r) {
    const double y = origin_m.y() + r * resolution_m;
    for (int c = 0; c < cols; ++c) {
      heights[static_cast<std::size_t>(r) * cols + c] =
          static_cast<float>(height(origin_m.x() + c * resolution_m, y));
    }
  }
  return HeightField(origin_m, resolution_m, rows, cols, std::move(heights));
}

void HeightField::BuildTiles() {
  tile_rows_ = (rows_ - 2) / kTileCells + 1;  // ceil((rows - 1) / kTileCells)
  tile_cols_ = (cols_ - 2) / kTileCells + 1;
  tile_max_m_.assign(static_cast<std::size_t>(tile_rows_) * tile_cols_,
                     -std::numeric_limits<float>::infinity());
  for (int r = 0; r < rows_; ++r) {
    // A sample on a tile boundary bounds the cells on both sides.
    const int tr_lo = std::max((r - 1) / kTileCells, 0);
    const int tr_hi = std::min(r / kTileCells, tile_rows_ - 1);
    for (int c = 0; c < cols_; ++c) {
      const int tc_lo = std::max((c - 1) / kTileCells, 0);
      const int tc_hi = std::min(c / kTileCells, tile_cols_ - 1);
      const float h = heights_m_[Index(r, c)];
      for (int tr = tr_lo; tr <= tr_hi; ++tr) {
        for (int tc = tc_lo; tc <= tc_hi; ++tc) {
          float& tile = tile_max_m_[static_cast<std::size_t>(tr) * tile_cols_ + tc];
          tile = std::max(tile, h);
        }
      }
    }
  }
}

double HeightField::HeightAt(double x_m, double y_m) const {
  const AxisCoord cx = ToAxisCoord(x_m, origin_m_.x(), resolution_m_, cols_);
  const AxisCoord cy = ToAxisCoord(y_m, origin_m_.y(), resolution_m_, rows_);
  const float* row0 = &heights_m_[Index(cy.index, cx.index)];
  const float* row1 = row0 + cols_;
  const double bottom = row0[0] + cx.fraction * (row0[1] - row0[0]);
  const double top = row1[0] + cx.fraction * (row1[1] - row1[0]);
  return bottom + cy.fraction * (top - bottom);
}

Eigen::Vector2d HeightField::GradientAt(double x_m, double y_m) const {
  const AxisCoord cx = ToAxisCoord(x_m, origin_m_.x(), resolution_m_, cols_);
  const AxisCoord cy = ToAxisCoord(y_m, origin_m_.y(), resolution_m_, rows_);
  const float* row0 = &heights_m_[Index(cy.index, cx.index)];
  const float* row1 = row0 + cols_;
  const double dzdx =
      ((1.0 - cy.fraction) * (row0[1] - row0[0]) + cy.fraction * (row1[1] - row1[0])) /
      resolution_m_;
  const double dzdy =
      ((1.0 - cx.fraction) * (row1[0] - row0[0]) + cx.fraction * (row1[1] - row0[1])) /
      resolution_m_;
  return Eigen::Vector2d(cx.clamped ? 0.0 : dzdx, cy.clamped ? 0.0 : dzdy);
}

Eigen::Vector3d HeightField::NormalAt(double x_m, double y_m) const {
  const Eigen::Vector2d g = GradientAt(x_m, y_m);
  return Eigen::Vector3d(-g.x(), -g.y(), 1.0).normalized();
}

bool HeightField::Contains(double x_m, double y_m) const {
  return x_m >= origin_m_.x() && x_m <= max_x_m() && y_m >= origin_m_.y() && y_m <= max_y_m();
}

double HeightField::Clearance(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                              double t) const {
  const Eigen::Vector3d p = origin + t * dir;
  return p.z() - HeightAt(p.x(), p.y());
}

double HeightField::Bisect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                           double above_t, double below_t) const {
  while (below_t - above_t > kBisectionTolM) {
    const double mid = 0.5 * (above_t + below_t);
    if (Clearance(origin, dir, mid) > 0.0) {
      above_t = mid;
    } else {
      below_t = mid;
    }
  }
  return 0.5 * (above_t + below_t);
}

std::optional<double> HeightField::MarchSegment(const Eigen::Vector3d& origin,
                                                const Eigen::Vector3d& dir, double t0,
                                                double t_first, double t1, double step) const {
  if (t_first > t0 && Clearance(origin, dir, t_first) <= 0.0) {
    return Bisect(origin, dir, t0, t_first);
  }
  double above_t = t_first;
  while (above_t < t1) {
    const double t = std::min(above_t + step, t1);
    if (Clearance(origin, dir, t) <= 0.0) return Bisect(origin, dir, above_t, t);
    above_t = t;
  }
  return std::nullopt;
}

std::optional<double> HeightField::IntersectRay(const Eigen::Vector3d& origin_world,
                                                const Eigen::Vector3d& unit_dir_world,
                                                double max_range_m) const {
  const Eigen::Vector3d& o = origin_world;
  const Eigen::Vector3d& d = unit_dir_world;
  double t0 = 0.0;
  double t1 = max_range_m;
  if (!(t1 >= 0.0) || !o.allFinite() || !d.allFinite()) return std::nullopt;
  if (!ClipToSlab(o.x(), d.x(), origin_m_.x(), max_x_m(), t0, t1) ||
      !ClipToSlab(o.y(), d.y(), origin_m_.y(), max_y_m(), t0, t1) ||
      !ClipBelow(o.z(), d.z(), max_height_m_, t0, t1)) {
    return std::nullopt;
  }
  if (Clearance(o, d, t0) <= 0.0) return t0;

  const double tile_m = kTileCells * resolution_m_;
  const double step = 0.5 * resolution_m_;
  TileAxisWalk wx = StartTileAxis(o.x(), d.x(), t0, origin_m_.x(), tile_m, tile_cols_);
  TileAxisWalk wy = StartTileAxis(o.y(), d.y(), t0, origin_m_.y(), tile_m, tile_rows_);
  double t = t0;
  while (true) {
    const double t_end = std::min({wx.t_next, wy.t_next, t1});
    if (t_end > t) {
      const double lowest_z = o.z() + d.z() * (d.z() < 0.0 ? t_end : t);
      const float tile_max =
          tile_max_m_[static_cast<std::size_t>(wy.index) * tile_cols_ + wx.index];
      if (lowest_z <= tile_max) {
        // Above the tile's highest sample nothing can be hit: start the
        // march where a descending ray comes down to it.
        const double t_top = d.z() < 0.0 ? (tile_max - o.z()) / d.z() : t;
        if (auto hit = MarchSegment(o, d, t, std::clamp(t_top, t, t_end), t_end, step)) {
          return hit;
        }
      }
      t = t_end;
    }
    if (t_end >= t1) return std::nullopt;
    TileAxisWalk& next = wx.t_next < wy.t_next ? wx : wy;
    next.index += next.step;
    next.t_next += next.t_delta;
    if (next.index < 0 || next.index >= (&next == &wx ? tile_cols_ : tile_rows_)) {
      return std::nullopt;  // left the grid
    }
  }
}

}  // namespace locus::sim
