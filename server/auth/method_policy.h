#ifndef LOCUS_SERVER_AUTH_METHOD_POLICY_H_
#define LOCUS_SERVER_AUTH_METHOD_POLICY_H_

// Which role each gRPC method of a locus-server needs: the one table of it.

#include <optional>

#include "absl/strings/string_view.h"
#include "server/auth/token_table.h"

namespace locus::server::auth {

struct MethodPolicy {
  // Anyone, with or without a token: health (for probes and load
  // balancers) and reflection (it describes only the public locus.v1
  // schema).
  bool open = false;
  // Otherwise the role a token needs; none: no token may call it (a method
  // missing from the table is refused, not let through).
  std::optional<Role> role;
};

// The policy of `full_method`, as gRPC names it
// ("/locus.v1.TerrainMapService/GetStats"):
//   ingest  StreamFrames, ReportFootContacts (and only for the token's sources)
//   read    GetElevationMap, WatchElevationMap, GetSubimages, GetStats,
//           GetCompensation, GetCalibration
//   admin   SetCalibration, ConfigureCompensation
//   open    /grpc.health.v1.Health/*, /grpc.reflection.v1alpha.ServerReflection/*
MethodPolicy PolicyOf(absl::string_view full_method);

// "GetStats" from "/locus.v1.TerrainMapService/GetStats", for messages.
absl::string_view ShortMethodName(absl::string_view full_method);

}  // namespace locus::server::auth

#endif  // LOCUS_SERVER_AUTH_METHOD_POLICY_H_
