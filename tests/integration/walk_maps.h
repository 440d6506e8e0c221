#ifndef LOCUS_TESTS_INTEGRATION_WALK_MAPS_H_
#define LOCUS_TESTS_INTEGRATION_WALK_MAPS_H_

// Maps over the ground the bridge's simulated obstacle-course walks see,
// asked of a server process through the real client library.

#include <cstring>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "client/terrain_map_client.h"
#include "core/elevation_map.h"
#include "gtest/gtest.h"
#include "locus/v1/terrain_map_service.pb.h"

namespace locus::testing {

// A world-frame map at 5 cm of the ground ahead of a walk from the origin
// along +x: x in [1.5, far_x_m], y in [-2, 2].
inline v1::MapRequest GroundAheadOfTheWalk(double far_x_m = 10.0) {
  v1::MapRequest request;
  for (auto [x, y] : {std::pair{1.5, -2.0}, {far_x_m, -2.0}, {far_x_m, 2.0}, {1.5, 2.0}}) {
    v1::Point2* p = request.add_polygon();
    p->set_x_m(x);
    p->set_y_m(y);
  }
  request.set_resolution_m(0.05);
  request.set_reference_frame(v1::REFERENCE_FRAME_WORLD);
  return request;
}

// Connects to `address`, waits up to 10 s for it, and asks for `request`.
inline absl::StatusOr<client::ElevationMapReply> RequestMap(const std::string& address,
                                                            const v1::MapRequest& request) {
  absl::StatusOr<std::unique_ptr<client::TerrainMapClient>> client =
      client::TerrainMapClient::Connect(address);
  if (!client.ok()) return client.status();
  if (absl::Status ready = (*client)->WaitForReady(absl::Seconds(10)); !ready.ok()) return ready;
  return (*client)->GetElevationMap(request, absl::Seconds(60));
}

// The same grid and every layer (label, elevation, upper bound, stddev)
// equal bit for bit, NaN included; the first difference otherwise.
inline ::testing::AssertionResult SameMapBitForBit(const core::ElevationMap& a,
                                                   const core::ElevationMap& b) {
  if (a.grid.rows != b.grid.rows || a.grid.cols != b.grid.cols) {
    return ::testing::AssertionFailure() << "grids differ";
  }
  if (a.label != b.label) return ::testing::AssertionFailure() << "labels differ";
  const auto same = [](const std::vector<float>& x, const std::vector<float>& y) {
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(float)) == 0;
  };
  if (!same(a.elevation_m, b.elevation_m))
    return ::testing::AssertionFailure() << "elevations differ";
  if (!same(a.upper_bound_m, b.upper_bound_m)) {
    return ::testing::AssertionFailure() << "upper bounds differ";
  }
  if (!same(a.stddev_m, b.stddev_m)) return ::testing::AssertionFailure() << "stddevs differ";
  return ::testing::AssertionSuccess();
}

}  // namespace locus::testing

#endif  // LOCUS_TESTS_INTEGRATION_WALK_MAPS_H_
