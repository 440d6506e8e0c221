#include "client/elevation_map_reply.h"

#include <string>
#include <utility>

#include "absl/strings/str_cat.h"
#include "proto/conversions.h"

namespace locus::client {

absl::StatusOr<ElevationMapReply> ElevationMapReplyFromProto(const v1::ElevationMap& reply,
                                                             std::string_view method) {
  absl::StatusOr<core::ElevationMap> map = proto::ElevationMapFromProto(reply);
  if (!map.ok()) {
    return absl::InternalError(absl::StrCat(
        std::string(method), ": the server's reply does not decode: ", map.status().message()));
  }
  ElevationMapReply out;
  out.map = *std::move(map);
  out.reference_frame = reply.reference_frame();
  return out;
}

}  // namespace locus::client
