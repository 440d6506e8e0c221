#ifndef LOCUS_CLIENT_ELEVATION_MAP_REPLY_H_
#define LOCUS_CLIENT_ELEVATION_MAP_REPLY_H_

#include <string_view>

#include "absl/status/statusor.h"
#include "core/elevation_map.h"
#include "locus/v1/elevation_map.pb.h"

namespace locus::client {

// A decoded elevation map with the frame it is expressed in.
// map.stats carries the server's MapStatistics.
struct ElevationMapReply {
  core::ElevationMap map;
  v1::ReferenceFrame reference_frame = v1::REFERENCE_FRAME_UNSPECIFIED;
};

// Decodes a map the server sent; INTERNAL ("<method>: the server's reply
// does not decode: ...") when it is malformed.
absl::StatusOr<ElevationMapReply> ElevationMapReplyFromProto(const v1::ElevationMap& reply,
                                                             std::string_view method);

}  // namespace locus::client

#endif  // LOCUS_CLIENT_ELEVATION_MAP_REPLY_H_
