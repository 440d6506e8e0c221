#ifndef LOCUS_CLIENT_MAP_REQUEST_BUILDER_H_
#define LOCUS_CLIENT_MAP_REQUEST_BUILDER_H_

// Turns command-line text into a locus.v1.MapRequest. Only the syntax is
// checked here; the server validates the geometry (vertex count, area,
// resolution range) and names the wire field.

#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "locus/v1/elevation_map.pb.h"
#include "locus/v1/geometry.pb.h"

namespace locus::client {

// "x1,y1;x2,y2;..." (metres, in the request frame) -> vertices. Spaces
// around numbers and one trailing ';' are allowed. Any vertex count parses;
// INVALID_ARGUMENT naming --polygon for empty text, a vertex that is not
// two comma-separated numbers, or a number that is not finite.
absl::StatusOr<std::vector<v1::Point2>> ParsePolygonFlag(std::string_view text);

// "world" -> REFERENCE_FRAME_WORLD, "body" -> REFERENCE_FRAME_BODY_CURRENT,
// "body_at" -> REFERENCE_FRAME_BODY_AT, "custom" -> REFERENCE_FRAME_CUSTOM
// (case-insensitive, '-' for '_'); INVALID_ARGUMENT naming --frame otherwise.
absl::StatusOr<v1::ReferenceFrame> ParseFrameFlag(std::string_view text);

// "x,y,z,yaw_deg" (metres in the world frame, heading in degrees about +z,
// counter-clockwise from +x) -> a level pose; INVALID_ARGUMENT naming --pose
// otherwise.
absl::StatusOr<v1::Pose> ParsePoseFlag(std::string_view text);

// "newest" or "fused" (case-insensitive); INVALID_ARGUMENT naming --policy.
absl::StatusOr<v1::MapPolicy> ParsePolicyFlag(std::string_view text);

// The console's map flags, as typed.
struct MapRequestFlags {
  std::string polygon;            // --polygon
  std::string frame;              // --frame
  double resolution_m = 0.0;      // --resolution, must be finite and > 0
  int max_images = 0;             // --max-images, >= 0 (0: no cap)
  std::string source_id;          // --source-id, empty: every source
  std::string pose;               // --pose, for body_at and custom only (and required there)
  std::string policy = "newest";  // --policy
};

// INVALID_ARGUMENT naming the flag.
absl::StatusOr<v1::MapRequest> BuildMapRequest(const MapRequestFlags& flags);

}  // namespace locus::client

#endif  // LOCUS_CLIENT_MAP_REQUEST_BUILDER_H_
