#ifndef LOCUS_CLIENT_LOAD_MAP_REQUEST_MIX_H_
#define LOCUS_CLIENT_LOAD_MAP_REQUEST_MIX_H_

#include <cstdint>
#include <random>
#include <vector>

#include "Eigen/Geometry"
#include "absl/base/thread_annotations.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "client/terrain_map_client.h"
#include "locus/v1/elevation_map.pb.h"

namespace locus::load {

// What a load run asks for:
// * kFoothold: a 1 m x 1 m WORLD map at 2.5 cm centred on a random point the
//   stored frames see (a planner's foothold query);
// * kSite: a WORLD map at 5 cm over the seen region's bounding box (at most
//   20 m x 20 m about its centre);
// * kBody: a BODY_CURRENT map 1.5-10 m ahead, 4 m wide, at 5 cm (the console's);
// * kCustom: the request given on the command line.
enum class Mix { kFoothold, kSite, kBody, kCustom };

// "foothold" | "site" | "body" | "custom"; INVALID_ARGUMENT naming --mix.
absl::StatusOr<Mix> ParseMix(absl::string_view text);

// World (x, y) points the stored frames see, and their bounding box.
struct SeenRegion {
  std::vector<Eigen::Vector2d> points_world;
  Eigen::AlignedBox2d bounds_world;
};

// The KNOWN cells of a coarse (`resolution_m`) BODY_CURRENT map of the square
// of half-side `radius_m` about the newest body pose, in world coordinates.
// FAILED_PRECONDITION when no cell is KNOWN (nothing stored sees the ground
// there); the server's status when the map fails.
absl::StatusOr<SeenRegion> DiscoverSeenRegion(client::TerrainMapClient& client, double radius_m,
                                              double resolution_m, absl::Duration deadline);

// The points of a world polygon ("--region") on a 0.25 m lattice: a seen
// region given instead of discovered. INVALID_ARGUMENT naming --region when
// the polygon holds no lattice point.
absl::StatusOr<SeenRegion> RegionFromPolygon(const std::vector<v1::Point2>& polygon_world);

// Makes the requests of a run; thread-safe. Foothold centres are drawn from
// the seen points by a generator seeded with `seed`, so a run is
// reproducible and not one map repeated.
class MapRequestMix {
 public:
  MapRequestMix(Mix mix, SeenRegion seen, v1::MapRequest custom, v1::MapPolicy policy,
                uint64_t seed);

  v1::MapRequest Next();

 private:
  const Mix mix_;
  const SeenRegion seen_;
  const v1::MapRequest custom_;
  const v1::MapPolicy policy_;
  absl::Mutex mutex_;
  std::mt19937_64 random_ ABSL_GUARDED_BY(mutex_);
};

}  // namespace locus::load

#endif  // LOCUS_CLIENT_LOAD_MAP_REQUEST_MIX_H_
