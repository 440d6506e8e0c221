#include "client/console_map_output.h"

#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/time/time.h"
#include "client/map_json.h"

namespace locus::client {
namespace {

absl::Status Prefixed(const std::string& what, const absl::Status& status) {
  return absl::Status(status.code(), absl::StrCat(what, ": ", status.message()));
}

// A one-cell request around the current body pose: its map's pose in the
// world is that body pose.
v1::MapRequest BodyPoseRequest(const std::string& source_id) {
  v1::MapRequest body;
  for (const auto& [x, y] : {std::pair{-0.5, -0.5}, {0.5, -0.5}, {0.5, 0.5}, {-0.5, 0.5}}) {
    v1::Point2* vertex = body.add_polygon();
    vertex->set_x_m(x);
    vertex->set_y_m(y);
  }
  body.set_resolution_m(1.0);
  body.set_reference_frame(v1::REFERENCE_FRAME_BODY_CURRENT);
  body.set_max_images(1);
  body.set_source_id(source_id);
  return body;
}

}  // namespace

absl::Status ReplaceFile(const std::string& path,
                         const std::function<absl::Status(const std::string&)>& write) {
  const std::string tmp = absl::StrCat(path, ".tmp");
  if (absl::Status status = write(tmp); !status.ok()) {
    std::remove(tmp.c_str());
    return status;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    return absl::FailedPreconditionError(
        absl::StrCat("cannot rename \"", tmp, "\" to \"", path, "\""));
  }
  return absl::OkStatus();
}

absl::StatusOr<Eigen::Vector3d> ParseWorldOrigin(const std::string& text) {
  const std::vector<std::string> parts = absl::StrSplit(text, ',');
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  bool ok = parts.size() == 2 || parts.size() == 3;
  for (std::size_t i = 0; ok && i < parts.size(); ++i) {
    const auto axis = static_cast<Eigen::Index>(i);
    ok = absl::SimpleAtod(parts[i], &origin[axis]) && std::isfinite(origin[axis]);
  }
  if (!ok) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--world-origin: expected \"easting,northing[,height]\" in metres, got \"", text, "\""));
  }
  return origin;
}

std::optional<MapPose2> RobotInMap(TerrainMapClient& client, const v1::MapRequest& request) {
  switch (request.reference_frame()) {
    case v1::REFERENCE_FRAME_BODY_CURRENT:
    case v1::REFERENCE_FRAME_BODY_AT:
      return MapPose2{};
    case v1::REFERENCE_FRAME_WORLD:
      break;
    default:
      return std::nullopt;
  }
  absl::StatusOr<ElevationMapReply> reply =
      client.GetElevationMap(BodyPoseRequest(request.source_id()), absl::Seconds(10));
  if (!reply.ok()) return std::nullopt;
  const core::Pose3& pose = reply->map.map_in_world;
  const Eigen::Vector3d heading = pose.rotation() * Eigen::Vector3d::UnitX();
  return MapPose2{pose.translation().x(), pose.translation().y(),
                  std::atan2(heading.y(), heading.x())};
}

absl::StatusOr<std::string> WriteMapFiles(const ElevationMapReply& reply, const MapOutputs& outputs,
                                          const std::optional<MapPose2>& robot) {
  const core::ElevationMap& map = reply.map;
  const std::string frame_name = v1::ReferenceFrame_Name(reply.reference_frame);
  RenderOptions render = outputs.picture;
  render.robot = robot;
  render.title = absl::StrFormat(
      "%s: %d x %d cells of %.3g m; %d images examined, %d skipped, %d used; compute %.1f ms",
      frame_name, map.grid.rows, map.grid.cols, map.grid.resolution_m, map.stats.images_examined,
      map.stats.images_skipped, map.stats.subimages_used, map.stats.compute_ms);
  const bool world = reply.reference_frame == v1::REFERENCE_FRAME_WORLD;
  const std::pair<std::string, std::function<absl::Status(const std::string&)>> files[] = {
      {outputs.png,
       [&](const std::string& path) { return WriteElevationMapPng(map, path, render); }},
      {outputs.geotiff,
       [&](const std::string& path) {
         return WriteElevationMapGeoTiff(map, world, outputs.placement, path);
       }},
      {outputs.json,
       [&](const std::string& path) {
         return WriteElevationMapJson(map, reply.reference_frame, path);
       }},
  };
  const char* const flags[] = {"--png", "--geotiff", "--json"};
  std::vector<std::string> written;
  for (std::size_t i = 0; i < std::size(files); ++i) {
    const auto& [path, write] = files[i];
    if (path.empty()) continue;
    if (absl::Status status = ReplaceFile(path, write); !status.ok()) {
      return Prefixed(absl::StrCat(flags[i], " ", path), status);
    }
    written.push_back(path);
  }
  return absl::StrFormat(
      "map %dx%d cells at %.3g m (%s): known %d, occluded %d, unknown %d; %d images examined, %d "
      "used; compute %.1f ms -> %s",
      map.grid.rows, map.grid.cols, map.grid.resolution_m, frame_name, map.stats.cells_known,
      map.stats.cells_occluded, map.stats.cells_unknown, map.stats.images_examined,
      map.stats.subimages_used, map.stats.compute_ms, absl::StrJoin(written, ", "));
}

}  // namespace locus::client
