#include "server/auth/method_policy.h"

#include <utility>

#include "absl/strings/match.h"
#include "absl/strings/strip.h"

namespace locus::server::auth {
namespace {

constexpr absl::string_view kServicePrefix = "/locus.v1.TerrainMapService/";

constexpr std::pair<absl::string_view, Role> kMethodRoles[] = {
    {"StreamFrames", Role::kIngest},  {"ReportFootContacts", Role::kIngest},
    {"GetElevationMap", Role::kRead}, {"WatchElevationMap", Role::kRead},
    {"GetSubimages", Role::kRead},    {"GetStats", Role::kRead},
    {"GetCompensation", Role::kRead}, {"GetCalibration", Role::kRead},
    {"SetCalibration", Role::kAdmin}, {"ConfigureCompensation", Role::kAdmin},
};

constexpr absl::string_view kOpenServicePrefixes[] = {
    "/grpc.health.v1.Health/",
    "/grpc.reflection.v1alpha.ServerReflection/",
};

}  // namespace

MethodPolicy PolicyOf(absl::string_view full_method) {
  for (absl::string_view prefix : kOpenServicePrefixes) {
    if (absl::StartsWith(full_method, prefix)) {
      MethodPolicy open;
      open.open = true;
      return open;
    }
  }
  if (absl::ConsumePrefix(&full_method, kServicePrefix)) {
    for (const auto& [method, role] : kMethodRoles) {
      if (method == full_method) {
        MethodPolicy needs_role;
        needs_role.role = role;
        return needs_role;
      }
    }
  }
  return MethodPolicy{};
}

absl::string_view ShortMethodName(absl::string_view full_method) {
  const std::size_t slash = full_method.rfind('/');
  return slash == absl::string_view::npos ? full_method : full_method.substr(slash + 1);
}

}  // namespace locus::server::auth
