#include "client/map_request_builder.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/string_view.h"

namespace locus::client {
namespace {

// Debian's Abseil keeps its own string_view.
absl::string_view Sv(std::string_view s) { return absl::string_view(s.data(), s.size()); }

constexpr char kPolygonSyntax[] = "expected \"x1,y1;x2,y2;...\" in metres";

absl::Status PolygonError(std::string_view what) {
  return absl::InvalidArgumentError(absl::StrCat("--polygon: ", Sv(what), "; ", kPolygonSyntax));
}

// Strict: the whole (trimmed) text must be a finite number.
bool ParseCoordinate(absl::string_view text, double* value) {
  text = absl::StripAsciiWhitespace(text);
  if (text.empty()) return false;
  return absl::SimpleAtod(text, value) && std::isfinite(*value);
}

}  // namespace

absl::StatusOr<std::vector<v1::Point2>> ParsePolygonFlag(std::string_view text) {
  absl::string_view rest = absl::StripAsciiWhitespace(Sv(text));
  if (rest.empty()) return PolygonError("empty");
  if (absl::EndsWith(rest, ";")) rest.remove_suffix(1);
  std::vector<v1::Point2> vertices;
  int index = 0;
  for (absl::string_view vertex : absl::StrSplit(rest, ';')) {
    ++index;
    const std::vector<absl::string_view> xy = absl::StrSplit(vertex, ',');
    if (xy.size() != 2) {
      return PolygonError(absl::StrCat("vertex ", index, " \"", vertex, "\" is not \"x,y\""));
    }
    double x = 0.0;
    double y = 0.0;
    if (!ParseCoordinate(xy[0], &x)) {
      return PolygonError(
          absl::StrCat("vertex ", index, " \"", vertex, "\": x is not a finite number"));
    }
    if (!ParseCoordinate(xy[1], &y)) {
      return PolygonError(
          absl::StrCat("vertex ", index, " \"", vertex, "\": y is not a finite number"));
    }
    v1::Point2& point = vertices.emplace_back();
    point.set_x_m(x);
    point.set_y_m(y);
  }
  return vertices;
}

absl::StatusOr<v1::ReferenceFrame> ParseFrameFlag(std::string_view text) {
  std::string lower = absl::AsciiStrToLower(absl::StripAsciiWhitespace(Sv(text)));
  std::replace(lower.begin(), lower.end(), '-', '_');
  if (lower == "world") return v1::REFERENCE_FRAME_WORLD;
  if (lower == "body") return v1::REFERENCE_FRAME_BODY_CURRENT;
  if (lower == "body_at") return v1::REFERENCE_FRAME_BODY_AT;
  if (lower == "custom") return v1::REFERENCE_FRAME_CUSTOM;
  return absl::InvalidArgumentError(
      absl::StrCat("--frame: \"", Sv(text), "\" is not one of world, body, body_at, custom"));
}

absl::StatusOr<v1::Pose> ParsePoseFlag(std::string_view text) {
  const std::vector<absl::string_view> parts = absl::StrSplit(Sv(text), ',');
  double values[4] = {0.0, 0.0, 0.0, 0.0};
  bool ok = parts.size() == 4;
  for (std::size_t i = 0; ok && i < parts.size(); ++i) ok = ParseCoordinate(parts[i], &values[i]);
  if (!ok) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--pose: expected \"x,y,z,yaw_deg\" (metres in the world frame, degrees), got \"", Sv(text),
        "\""));
  }
  v1::Pose pose;
  pose.mutable_translation_m()->set_x(values[0]);
  pose.mutable_translation_m()->set_y(values[1]);
  pose.mutable_translation_m()->set_z(values[2]);
  const double half_yaw_rad = 0.5 * values[3] * M_PI / 180.0;
  pose.mutable_rotation()->set_w(std::cos(half_yaw_rad));
  pose.mutable_rotation()->set_z(std::sin(half_yaw_rad));
  return pose;
}

absl::StatusOr<v1::MapPolicy> ParsePolicyFlag(std::string_view text) {
  const std::string lower = absl::AsciiStrToLower(absl::StripAsciiWhitespace(Sv(text)));
  if (lower == "newest") return v1::MAP_POLICY_NEWEST;
  if (lower == "fused") return v1::MAP_POLICY_FUSED;
  return absl::InvalidArgumentError(
      absl::StrCat("--policy: \"", Sv(text), "\" is not one of newest, fused"));
}

absl::StatusOr<v1::MapRequest> BuildMapRequest(const MapRequestFlags& flags) {
  v1::MapRequest request;
  absl::StatusOr<std::vector<v1::Point2>> polygon = ParsePolygonFlag(flags.polygon);
  if (!polygon.ok()) return polygon.status();
  for (v1::Point2& vertex : *polygon) *request.add_polygon() = std::move(vertex);

  absl::StatusOr<v1::ReferenceFrame> frame = ParseFrameFlag(flags.frame);
  if (!frame.ok()) return frame.status();
  request.set_reference_frame(*frame);
  const bool posed = *frame == v1::REFERENCE_FRAME_BODY_AT || *frame == v1::REFERENCE_FRAME_CUSTOM;
  if (posed && flags.pose.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("--pose: required with --frame ", flags.frame, " (the map frame's pose)"));
  }
  if (!posed && !flags.pose.empty()) {
    return absl::InvalidArgumentError("--pose: only with --frame body_at or custom");
  }
  if (posed) {
    absl::StatusOr<v1::Pose> pose = ParsePoseFlag(flags.pose);
    if (!pose.ok()) return pose.status();
    *request.mutable_pose_in_world() = *std::move(pose);
  }

  if (!std::isfinite(flags.resolution_m) || flags.resolution_m <= 0.0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--resolution: must be a finite number of metres > 0, got ", flags.resolution_m));
  }
  request.set_resolution_m(flags.resolution_m);

  if (flags.max_images < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("--max-images: must be >= 0 (0: no cap), got ", flags.max_images));
  }
  request.set_max_images(static_cast<uint32_t>(flags.max_images));
  absl::StatusOr<v1::MapPolicy> policy = ParsePolicyFlag(flags.policy);
  if (!policy.ok()) return policy.status();
  request.set_policy(*policy);
  request.set_source_id(flags.source_id);
  return request;
}

}  // namespace locus::client
