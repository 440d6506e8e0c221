#ifndef LOCUS_SENSOR_BRIDGE_SIM_HEIGHT_FIELD_H_
#define LOCUS_SENSOR_BRIDGE_SIM_HEIGHT_FIELD_H_

#include <cstddef>
#include <functional>
#include <optional>
#include <vector>

#include "Eigen/Core"
#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace locus::sim {

// Ground-truth terrain: heights (metres, world z up) sampled on a regular
// grid in the world x-y plane. The true surface is the bilinear interpolant
// of the samples.
//
//   sample (r, c) lies at origin_m + (c * resolution_m, r * resolution_m):
//   col c runs along +x, row r along +y; storage is row-major (r * cols + c).
//
// The grid covers [origin.x, origin.x + (cols-1)*res] x
// [origin.y, origin.y + (rows-1)*res]. Immutable once built; copying copies
// every sample (an obstacle course is ~15 MB), so share one by pointer.
class HeightField {
 public:
  // Cells per side of the square tiles whose maximum heights let
  // IntersectRay skip empty space.
  static constexpr int kTileCells = 8;

  // Validating factory. INVALID_ARGUMENT naming the argument when the
  // resolution is not finite and > 0, rows or cols < 2, the origin is not
  // finite, heights_m.size() != rows * cols, or a height is not finite.
  static absl::StatusOr<HeightField> Create(Eigen::Vector2d origin_m, double resolution_m, int rows,
                                            int cols, std::vector<float> heights_m);

  // As Create(); the arguments must be valid (aborts with the message
  // otherwise: a programming error, not a recoverable one).
  HeightField(Eigen::Vector2d origin_m, double resolution_m, int rows, int cols,
              std::vector<float> heights_m);

  // Samples `height(x_m, y_m)` (metres, world frame) at every grid point.
  static HeightField FromFunction(Eigen::Vector2d origin_m, double resolution_m, int rows, int cols,
                                  const std::function<double(double x, double y)>& height);

  // Height of the bilinear surface (metres) at world (x, y). Outside the
  // grid the coordinates are clamped to its border.
  double HeightAt(double x_m, double y_m) const;

  // Gradient (dz/dx, dz/dy) of the bilinear surface at (x, y), of the cell
  // containing the (clamped) point; zero along a clamped axis outside.
  Eigen::Vector2d GradientAt(double x_m, double y_m) const;

  // Upward unit normal of the surface at (x, y), world frame.
  Eigen::Vector3d NormalAt(double x_m, double y_m) const;

  // True when (x, y) lies within the grid's extent (borders included).
  bool Contains(double x_m, double y_m) const;

  // Distance (metres) along the ray origin_world + t * unit_dir_world, t in
  // [0, max_range_m], to the first point inside the terrain, treating the
  // terrain as the solid below the surface over the grid's extent. Marches
  // with steps of at most half the resolution from where the ray enters the
  // slab z <= max_height_m(), skipping tiles the ray passes above, then
  // bisects the bracket to 1e-5 m. Returns 0 for an origin below the surface
  // and nullopt when there is no hit within max_range_m or before the ray
  // leaves the grid's x-y extent. Surface features thinner than the step
  // can be missed. `unit_dir_world` must have unit norm.
  std::optional<double> IntersectRay(const Eigen::Vector3d& origin_world,
                                     const Eigen::Vector3d& unit_dir_world,
                                     double max_range_m) const;

  const Eigen::Vector2d& origin_m() const { return origin_m_; }
  double resolution_m() const { return resolution_m_; }
  int rows() const { return rows_; }
  int cols() const { return cols_; }
  // Largest x and y (metres) the grid covers.
  double max_x_m() const { return origin_m_.x() + (cols_ - 1) * resolution_m_; }
  double max_y_m() const { return origin_m_.y() + (rows_ - 1) * resolution_m_; }
  double min_height_m() const { return min_height_m_; }
  double max_height_m() const { return max_height_m_; }

  // Sample (r, c), metres; r in [0, rows), c in [0, cols).
  float sample(int row, int col) const { return heights_m_[Index(row, col)]; }
  const std::vector<float>& samples() const { return heights_m_; }

 private:
  std::size_t Index(int row, int col) const { return static_cast<std::size_t>(row) * cols_ + col; }
  void BuildTiles();
  // Ray height above the surface at parameter t.
  double Clearance(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t) const;
  // First t in [t0, t1] at which the ray is at or below the surface, or
  // nullopt. The ray is above the surface at t0 and cannot meet it before
  // t_first (in [t0, t1]); from there it marches in steps of `step`.
  std::optional<double> MarchSegment(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                     double t0, double t_first, double t1, double step) const;
  double Bisect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double above_t,
                double below_t) const;

  Eigen::Vector2d origin_m_;
  double resolution_m_;
  int rows_;
  int cols_;
  std::vector<float> heights_m_;
  double min_height_m_ = 0.0;
  double max_height_m_ = 0.0;
  // Maximum sample over each tile of kTileCells x kTileCells cells
  // (corner samples included, so it bounds the bilinear surface over it).
  int tile_rows_ = 0;
  int tile_cols_ = 0;
  std::vector<float> tile_max_m_;
};

}  // namespace locus::sim

#endif  // LOCUS_SENSOR_BRIDGE_SIM_HEIGHT_FIELD_H_
