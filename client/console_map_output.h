#ifndef LOCUS_CLIENT_CONSOLE_MAP_OUTPUT_H_
#define LOCUS_CLIENT_CONSOLE_MAP_OUTPUT_H_

// The files locus-console writes for each map it receives.

#include <functional>
#include <optional>
#include <string>

#include "Eigen/Core"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "client/elevation_map_reply.h"
#include "client/geotiff_export.h"
#include "client/map_rendering.h"
#include "client/terrain_map_client.h"

namespace locus::client {

// The files a map is written to; empty names are not written.
struct MapOutputs {
  std::string png;
  std::string json;
  std::string geotiff;
  GeoTiffPlacement placement;
  RenderOptions picture;  // the colour range and the region; title and robot per map
};

// Writes `path` through a temporary file renamed over it, so that a viewer
// reloading it while a watch rewrites it never reads half a file.
absl::Status ReplaceFile(const std::string& path,
                         const std::function<absl::Status(const std::string&)>& write);

// "easting,northing[,height]" in metres.
absl::StatusOr<Eigen::Vector3d> ParseWorldOrigin(const std::string& text);

// Where the robot is in the map of `request`: the origin of a body frame;
// in the world, the body pose of the newest stored frame (a one-cell
// BODY_CURRENT map tells it); none for a custom frame or when the server
// cannot say.
std::optional<MapPose2> RobotInMap(TerrainMapClient& client, const v1::MapRequest& request);

// Writes every file `outputs` names for `reply` (the robot drawn in the
// PNG when given): the one-line summary of the map and the files, or the
// first failure, naming its flag and file.
absl::StatusOr<std::string> WriteMapFiles(const ElevationMapReply& reply, const MapOutputs& outputs,
                                          const std::optional<MapPose2>& robot);

}  // namespace locus::client

#endif  // LOCUS_CLIENT_CONSOLE_MAP_OUTPUT_H_
