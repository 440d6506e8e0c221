#ifndef LOCUS_CORE_GROUND_FOOTPRINT_H_
#define LOCUS_CORE_GROUND_FOOTPRINT_H_

#include <vector>

#include "Eigen/Core"
#include "core/polygon.h"
#include "core/preprocessed_frame.h"

namespace locus::core {

// The ground a frame can say anything about, in the world x-y plane: a
// convex polygon containing the x-y of every measured ray, from the sensor
// origin to each valid return. A cell outside it gets no evidence from the
// frame, neither a surface (the returns) nor free space above an occluded
// cell (the rays before their returns), so it is a safe first filter for
// "which frames can see this region".
//
// It is the 16-sided discrete oriented polytope of those points: the
// intersection of the 16 half-planes d_i . p <= max_points d_i . p, d_i at
// multiples of 22.5 degrees. Computing it costs 8 dot products per valid
// pixel (no sort), and it exceeds the points' convex hull by little.
struct GroundFootprint {
  // Counter-clockwise vertices (at most 16), world x-y, metres; empty when
  // the frame has no valid pixel.
  Polygon2 polygon_world;
  // Bounds of the vertices; min > max when empty.
  Eigen::Vector2d min_xy_m = Eigen::Vector2d::Constant(1.0);
  Eigen::Vector2d max_xy_m = Eigen::Vector2d::Constant(-1.0);

  bool empty() const { return polygon_world.vertices_m.empty(); }
};

// The footprint of a preprocessed frame's valid pixels and its sensor
// origin (world frame).
GroundFootprint ComputeGroundFootprint(const PreprocessedFrame& frame);

// The same from world x-y points (at least one); what the above uses.
GroundFootprint FootprintOfPoints(const std::vector<Eigen::Vector2d>& points_xy_m);

// True when the convex `footprint` and the simple polygon `polygon` (any
// winding, convex or concave, same frame) share at least one point.
bool FootprintMeetsPolygon(const GroundFootprint& footprint, const Polygon2& polygon);

// The convex hull of points (Andrew's monotone chain), counter-clockwise,
// collinear points dropped. Fewer than 3 distinct points give what there is.
Polygon2 ConvexHull(std::vector<Eigen::Vector2d> points);

}  // namespace locus::core

#endif  // LOCUS_CORE_GROUND_FOOTPRINT_H_
