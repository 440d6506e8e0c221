#include "client/load/map_request_mix.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/elevation_map.h"
#include "core/polygon.h"

namespace locus::load {
namespace {

constexpr double kFootholdSideM = 1.0;
constexpr double kFootholdResolutionM = 0.025;
constexpr double kMapResolutionM = 0.05;
constexpr double kSiteMaxSideM = 20.0;
constexpr double kRegionLatticeM = 0.25;

void AddRectangle(double x0, double y0, double x1, double y1, v1::MapRequest* request) {
  for (const auto& [x, y] : {std::pair{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}) {
    v1::Point2* vertex = request->add_polygon();
    vertex->set_x_m(x);
    vertex->set_y_m(y);
  }
}

SeenRegion WithBounds(std::vector<Eigen::Vector2d> points) {
  SeenRegion seen;
  for (const Eigen::Vector2d& p : points) seen.bounds_world.extend(p);
  seen.points_world = std::move(points);
  return seen;
}

}  // namespace

absl::StatusOr<Mix> ParseMix(absl::string_view text) {
  if (text == "foothold") return Mix::kFoothold;
  if (text == "site") return Mix::kSite;
  if (text == "body") return Mix::kBody;
  if (text == "custom") return Mix::kCustom;
  return absl::InvalidArgumentError(
      absl::StrCat("--mix: '", text, "' is not one of foothold, site, body, custom"));
}

absl::StatusOr<SeenRegion> DiscoverSeenRegion(client::TerrainMapClient& client, double radius_m,
                                              double resolution_m, absl::Duration deadline) {
  v1::MapRequest request;
  request.set_reference_frame(v1::REFERENCE_FRAME_BODY_CURRENT);
  request.set_resolution_m(resolution_m);
  AddRectangle(-radius_m, -radius_m, radius_m, radius_m, &request);
  absl::StatusOr<client::ElevationMapReply> reply = client.GetElevationMap(request, deadline);
  if (!reply.ok()) return reply.status();
  const core::ElevationMap& map = reply->map;
  std::vector<Eigen::Vector2d> points;
  for (int r = 0; r < map.grid.rows; ++r) {
    for (int c = 0; c < map.grid.cols; ++c) {
      if (map.label[map.grid.Index(r, c)] != static_cast<uint8_t>(core::CellLabel::kKnown))
        continue;
      const Eigen::Vector2d centre = map.grid.CellCenter(r, c);
      points.push_back((map.map_in_world * Eigen::Vector3d(centre.x(), centre.y(), 0.0)).head<2>());
    }
  }
  if (points.empty()) {
    return absl::FailedPreconditionError(absl::StrCat(
        "no stored frame sees the ground within ", radius_m,
        " m of the newest body pose (a map there has no KNOWN cell): send frames first, or "
        "give --region"));
  }
  return WithBounds(std::move(points));
}

absl::StatusOr<SeenRegion> RegionFromPolygon(const std::vector<v1::Point2>& polygon_world) {
  core::Polygon2 polygon;
  for (const v1::Point2& p : polygon_world) polygon.vertices_m.emplace_back(p.x_m(), p.y_m());
  if (absl::Status valid = core::ValidatePolygon(polygon, "--region"); !valid.ok()) return valid;
  const auto [lo, hi] = core::PolygonBounds(polygon);
  std::vector<Eigen::Vector2d> points;
  for (double x = std::floor(lo.x() / kRegionLatticeM) * kRegionLatticeM; x <= hi.x();
       x += kRegionLatticeM) {
    for (double y = std::floor(lo.y() / kRegionLatticeM) * kRegionLatticeM; y <= hi.y();
         y += kRegionLatticeM) {
      if (core::PolygonContainsPoint(polygon, {x, y})) points.emplace_back(x, y);
    }
  }
  if (points.empty()) {
    return absl::InvalidArgumentError("--region: the polygon holds no point of a 0.25 m lattice");
  }
  return WithBounds(std::move(points));
}

MapRequestMix::MapRequestMix(Mix mix, SeenRegion seen, v1::MapRequest custom, v1::MapPolicy policy,
                             uint64_t seed)
    : mix_(mix),
      seen_(std::move(seen)),
      custom_(std::move(custom)),
      policy_(policy),
      random_(seed) {}

v1::MapRequest MapRequestMix::Next() {
  if (mix_ == Mix::kCustom) return custom_;
  v1::MapRequest request;
  request.set_policy(policy_);
  switch (mix_) {
    case Mix::kFoothold: {
      size_t pick;
      {
        absl::MutexLock lock(&mutex_);
        pick = std::uniform_int_distribution<size_t>(0, seen_.points_world.size() - 1)(random_);
      }
      const Eigen::Vector2d& centre = seen_.points_world[pick];
      const double half = kFootholdSideM / 2;
      request.set_reference_frame(v1::REFERENCE_FRAME_WORLD);
      request.set_resolution_m(kFootholdResolutionM);
      AddRectangle(centre.x() - half, centre.y() - half, centre.x() + half, centre.y() + half,
                   &request);
      break;
    }
    case Mix::kSite: {
      const Eigen::Vector2d centre = seen_.bounds_world.center();
      const Eigen::Vector2d half =
          (seen_.bounds_world.sizes() / 2).cwiseMin(kSiteMaxSideM / 2).cwiseMax(kMapResolutionM);
      request.set_reference_frame(v1::REFERENCE_FRAME_WORLD);
      request.set_resolution_m(kMapResolutionM);
      AddRectangle(centre.x() - half.x(), centre.y() - half.y(), centre.x() + half.x(),
                   centre.y() + half.y(), &request);
      break;
    }
    case Mix::kBody:
      request.set_reference_frame(v1::REFERENCE_FRAME_BODY_CURRENT);
      request.set_resolution_m(kMapResolutionM);
      AddRectangle(1.5, -2.0, 10.0, 2.0, &request);
      break;
    case Mix::kCustom:
      break;
  }
  return request;
}

}  // namespace locus::load
