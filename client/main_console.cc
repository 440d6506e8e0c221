// locus-console: the operator's console. One command for now:
//
//   locus-console map --server ADDR --frame world|body
//       --polygon "x1,y1;x2,y2;..." --resolution M --png FILE
//       [--json FILE] [--max-images N] [--deadline-s S] [--source-id ID]
//
// asks the server for an elevation map and writes a picture (and a JSON
// summary). Exit codes: 0 done, 1 the call or a write failed, 2 bad usage.

#include <cmath>
#include <cstdint>
#include <iostream>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/flags/usage_config.h"
#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/time.h"
#include "client/command_line.h"
#include "client/map_rendering.h"
#include "client/map_request_builder.h"
#include "client/terrain_map_client.h"

ABSL_FLAG(std::string, server, "", "Server address, host:port (required)");
ABSL_FLAG(std::string, frame, "", "Map frame: world | body (the current body pose) (required)");
ABSL_FLAG(std::string, polygon, "",
          "Region of interest in the map frame, metres: \"x1,y1;x2,y2;...\", at least 3 "
          "vertices (required)");
ABSL_FLAG(double, resolution, 0.0, "Cell edge in metres, > 0 (required)");
ABSL_FLAG(std::string, png, "", "Write the rendered map to this PNG file (required)");
ABSL_FLAG(std::string, json, "",
          "Also write the map's geometry, label counts and statistics "
          "to this JSON file");
ABSL_FLAG(int32_t, max_images, 0, "Examine at most this many frames, newest first; 0: all");
ABSL_FLAG(double, deadline_s, 30.0, "Deadline of the map request, seconds");
ABSL_FLAG(std::string, source_id, "", "Use only frames of this source; empty: every source");

namespace locus::client {
namespace {

constexpr char kUsage[] =
    "locus-console map --server ADDR --frame world|body --polygon \"x1,y1;x2,y2;...\" "
    "--resolution M --png FILE [--json FILE] [--max-images N] [--deadline-s S] "
    "[--source-id ID]";

int UsageError(const std::string& message) {
  std::cerr << "locus-console: " << message << "\nusage: " << kUsage
            << "\n(flag names take '-' or '_'; --help lists them)\n";
  return kExitUsage;
}

int Failure(const std::string& what, const absl::Status& status) {
  std::cerr << "locus-console: " << what << " failed: " << absl::StatusCodeToString(status.code())
            << ": " << status.message() << "\n";
  return kExitFailure;
}

int RunMap() {
  const std::string server = absl::GetFlag(FLAGS_server);
  const std::string png = absl::GetFlag(FLAGS_png);
  if (server.empty()) return UsageError("--server: required");
  if (png.empty()) return UsageError("--png: required");
  const double deadline_s = absl::GetFlag(FLAGS_deadline_s);
  if (!std::isfinite(deadline_s) || deadline_s <= 0.0) {
    return UsageError(absl::StrCat("--deadline-s: must be > 0, got ", deadline_s));
  }

  MapRequestFlags flags;
  flags.polygon = absl::GetFlag(FLAGS_polygon);
  flags.frame = absl::GetFlag(FLAGS_frame);
  flags.resolution_m = absl::GetFlag(FLAGS_resolution);
  flags.max_images = absl::GetFlag(FLAGS_max_images);
  flags.source_id = absl::GetFlag(FLAGS_source_id);
  if (flags.frame.empty()) return UsageError("--frame: required (world or body)");
  if (flags.polygon.empty()) return UsageError("--polygon: required");
  if (flags.resolution_m == 0.0) return UsageError("--resolution: required");
  absl::StatusOr<v1::MapRequest> request = BuildMapRequest(flags);
  if (!request.ok()) return UsageError(std::string(request.status().message()));

  absl::StatusOr<std::unique_ptr<TerrainMapClient>> client = TerrainMapClient::Connect(server);
  if (!client.ok()) {
    return UsageError(absl::StrCat("--server: ", client.status().message()));
  }
  absl::StatusOr<ElevationMapReply> reply =
      (*client)->GetElevationMap(*request, absl::Seconds(deadline_s));
  if (!reply.ok()) return Failure(absl::StrCat("map request to ", server), reply.status());

  const core::ElevationMap& map = reply->map;
  const std::string frame_name = v1::ReferenceFrame_Name(reply->reference_frame);
  RenderOptions render;
  render.title =
      absl::StrFormat("%s: %d x %d cells of %.3g m, %d images examined", frame_name, map.grid.rows,
                      map.grid.cols, map.grid.resolution_m, map.stats.images_examined);
  if (absl::Status status = WriteElevationMapPng(map, png, render); !status.ok()) {
    return Failure(absl::StrCat("writing --png ", png), status);
  }
  const std::string json = absl::GetFlag(FLAGS_json);
  if (!json.empty()) {
    if (absl::Status status = WriteElevationMapJson(map, reply->reference_frame, json);
        !status.ok()) {
      return Failure(absl::StrCat("writing --json ", json), status);
    }
  }
  std::cout << absl::StrFormat(
      "map %dx%d cells at %.3g m (%s): known %d, occluded %d, unknown %d; %d images examined, "
      "%d used; compute %.1f ms -> %s%s\n",
      map.grid.rows, map.grid.cols, map.grid.resolution_m, frame_name, map.stats.cells_known,
      map.stats.cells_occluded, map.stats.cells_unknown, map.stats.images_examined,
      map.stats.subimages_used, map.stats.compute_ms, png, json.empty() ? "" : ", " + json);
  return kExitOk;
}

int Main(int argc, char** argv) {
  absl::SetProgramUsageMessage(kUsage);
  absl::FlagsUsageConfig usage_config;
  usage_config.contains_help_flags = [](absl::string_view path) {
    return absl::EndsWith(path, "client/main_console.cc");
  };
  usage_config.contains_helpshort_flags = usage_config.contains_help_flags;
  absl::SetFlagsUsageConfig(usage_config);
  absl::StatusOr<CommandLine> command_line = CommandLine::Prepare(argc, argv);
  if (!command_line.ok()) return UsageError(std::string(command_line.status().message()));
  const std::vector<char*> positional =
      absl::ParseCommandLine(command_line->argc(), command_line->argv());
  if (positional.size() < 2) return UsageError("missing command (expected: map)");
  const std::string command = positional[1];
  if (command != "map") return UsageError(absl::StrCat("unknown command \"", command, "\""));
  if (positional.size() > 2) {
    return UsageError(absl::StrCat("unexpected argument \"", positional[2], "\""));
  }
  return RunMap();
}

}  // namespace
}  // namespace locus::client

int main(int argc, char** argv) { return locus::client::Main(argc, argv); }
