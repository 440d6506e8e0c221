#ifndef LOCUS_PROTO_CONVERSIONS_H_
#define LOCUS_PROTO_CONVERSIONS_H_

// The one place that converts between locus.v1 wire messages and core types.
// Every FromProto validates and answers INVALID_ARGUMENT naming the wire
// field (e.g. "range_counts", "polygon", "resolution_m").

#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/elevation_map.h"
#include "core/locus_solver.h"
#include "core/pose.h"
#include "core/range_frame.h"
#include "core/subimage.h"
#include "locus/v1/elevation_map.pb.h"
#include "locus/v1/frame.pb.h"
#include "locus/v1/geometry.pb.h"
#include "proto/status_details.h"  // StatusToProto, StatusFromProto

namespace locus::proto {

// An all-zero quaternion (unset message) is refused; others are normalised.
absl::StatusOr<core::Pose3> PoseFromProto(const v1::Pose& pose, std::string_view field);
void PoseToProto(const core::Pose3& pose, v1::Pose* out);

// Decodes and validates (core::ValidateNewFrame) a wire frame.
absl::StatusOr<core::RangeFrame> FrameFromProto(const v1::Frame& frame);
void FrameToProto(const core::RangeFrame& frame, v1::Frame* out);

// A map request with its geometry validated. For BODY_CURRENT the server
// fills spec.map_in_world from its newest frame; for WORLD it is identity;
// for BODY_AT and CUSTOM it is pose_in_world.
struct ParsedMapRequest {
  core::MapSpec spec;
  v1::ReferenceFrame reference_frame = v1::REFERENCE_FRAME_UNSPECIFIED;
  v1::MapPolicy policy = v1::MAP_POLICY_NEWEST;
  std::string source_id;
};
absl::StatusOr<ParsedMapRequest> MapRequestFromProto(const v1::MapRequest& request);

// A subimage request with its prism validated: polygon_world (a valid
// polygon), band (required, finite, min_m < max_m), max_images (fits an
// int). The prism is in the world frame.
struct ParsedSubimageRequest {
  core::RegionPrism prism;
  int max_images = 0;
  std::string source_id;
};
absl::StatusOr<ParsedSubimageRequest> SubimageRequestFromProto(const v1::SubimageRequest& request);

// Encodes rectangle `rect` (inside the image, not empty) of `frame`.
void SubimageToProto(const core::PreprocessedFrame& frame, const core::PixelRect& rect,
                     v1::Subimage* out);
// Decodes and checks a subimage: the full geometry valid, the rectangle
// inside it, the byte lengths matching the rectangle, the pose rigid.
absl::StatusOr<core::Subimage> SubimageFromProto(const v1::Subimage& subimage);

void ElevationMapToProto(const core::ElevationMap& map, v1::ReferenceFrame reference_frame,
                         v1::ElevationMap* out);
absl::StatusOr<core::ElevationMap> ElevationMapFromProto(const v1::ElevationMap& map);

}  // namespace locus::proto

#endif  // LOCUS_PROTO_CONVERSIONS_H_
