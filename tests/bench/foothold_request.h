#ifndef LOCUS_TESTS_BENCH_FOOTHOLD_REQUEST_H_
#define LOCUS_TESTS_BENCH_FOOTHOLD_REQUEST_H_

// The foothold map request of the benches that go through the wire format:
// foothold_walk.h's polygon, 2.5 cm, in the world frame. Apart from
// foothold_walk.h so that the solver-only benches need no protobuf.

#include "locus/v1/elevation_map.pb.h"
#include "tests/bench/foothold_walk.h"

namespace locus {

inline v1::MapRequest FootholdMapRequest(v1::MapPolicy policy = v1::MAP_POLICY_NEWEST) {
  v1::MapRequest request;
  for (const Eigen::Vector2d& v : FootholdPolygon().vertices_m) {
    v1::Point2* p = request.add_polygon();
    p->set_x_m(v.x());
    p->set_y_m(v.y());
  }
  request.set_resolution_m(0.025);
  request.set_reference_frame(v1::REFERENCE_FRAME_WORLD);
  request.set_policy(policy);
  return request;
}

}  // namespace locus

#endif  // LOCUS_TESTS_BENCH_FOOTHOLD_REQUEST_H_
