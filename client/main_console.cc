// locus-console: the operator's console.
//
//   locus-console map --server ADDR --frame world|body
//       --polygon "x1,y1;x2,y2;..." --resolution M --png FILE
//       [--json FILE] [--max-images N] [--deadline-s S] [--source-id ID]
//
// asks the server for an elevation map and writes a picture (and a JSON
// summary).
//
//   locus-console watch ... (the same map flags) [--count N]
//
// subscribes to the region (WatchElevationMap) and rewrites the picture
// (and the JSON) each time the server sends a fresh map; exits after N maps
// (0: when the server ends the watch). Exit codes: 0 done, 1 the call or a
// write failed, 2 bad usage.

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <iostream>
#include <memory>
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
ABSL_FLAG(int32_t, count, 0,
          "watch: exit after this many maps; 0: until the server ends the watch or Ctrl-C");

namespace locus::client {
namespace {

constexpr char kUsage[] =
    "locus-console map|watch --server ADDR --frame world|body --polygon \"x1,y1;x2,y2;...\" "
    "--resolution M --png FILE [--json FILE] [--max-images N] [--source-id ID] "
    "[map: --deadline-s S] [watch: --count N]";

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

// The request the map flags describe; a usage message when they are wrong.
absl::StatusOr<v1::MapRequest> RequestFromFlags() {
  MapRequestFlags flags;
  flags.polygon = absl::GetFlag(FLAGS_polygon);
  flags.frame = absl::GetFlag(FLAGS_frame);
  flags.resolution_m = absl::GetFlag(FLAGS_resolution);
  flags.max_images = absl::GetFlag(FLAGS_max_images);
  flags.source_id = absl::GetFlag(FLAGS_source_id);
  if (flags.frame.empty()) return absl::InvalidArgumentError("--frame: required (world or body)");
  if (flags.polygon.empty()) return absl::InvalidArgumentError("--polygon: required");
  if (flags.resolution_m == 0.0) return absl::InvalidArgumentError("--resolution: required");
  return BuildMapRequest(flags);
}

// Writes `path` through a temporary file renamed over it, so that a viewer
// reloading it while a watch rewrites it never reads half a file.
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

// Writes the PNG (and the JSON) of `reply` and prints its one-line summary;
// exit code.
int WriteMap(const ElevationMapReply& reply, const std::string& png, const std::string& json,
             const std::string& prefix) {
  const core::ElevationMap& map = reply.map;
  const std::string frame_name = v1::ReferenceFrame_Name(reply.reference_frame);
  RenderOptions render;
  render.title =
      absl::StrFormat("%s: %d x %d cells of %.3g m, %d images examined", frame_name, map.grid.rows,
                      map.grid.cols, map.grid.resolution_m, map.stats.images_examined);
  if (absl::Status status = ReplaceFile(
          png, [&](const std::string& path) { return WriteElevationMapPng(map, path, render); });
      !status.ok()) {
    return Failure(absl::StrCat("writing --png ", png), status);
  }
  if (!json.empty()) {
    if (absl::Status status = ReplaceFile(json,
                                          [&](const std::string& path) {
                                            return WriteElevationMapJson(map, reply.reference_frame,
                                                                         path);
                                          });
        !status.ok()) {
      return Failure(absl::StrCat("writing --json ", json), status);
    }
  }
  std::cout << prefix
            << absl::StrFormat(
                   "map %dx%d cells at %.3g m (%s): known %d, occluded %d, unknown %d; %d images "
                   "examined, %d used; compute %.1f ms -> %s%s\n",
                   map.grid.rows, map.grid.cols, map.grid.resolution_m, frame_name,
                   map.stats.cells_known, map.stats.cells_occluded, map.stats.cells_unknown,
                   map.stats.images_examined, map.stats.subimages_used, map.stats.compute_ms, png,
                   json.empty() ? "" : ", " + json)
            << std::flush;
  return kExitOk;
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
  absl::StatusOr<v1::MapRequest> request = RequestFromFlags();
  if (!request.ok()) return UsageError(std::string(request.status().message()));

  absl::StatusOr<std::unique_ptr<TerrainMapClient>> client = TerrainMapClient::Connect(server);
  if (!client.ok()) {
    return UsageError(absl::StrCat("--server: ", client.status().message()));
  }
  absl::StatusOr<ElevationMapReply> reply =
      (*client)->GetElevationMap(*request, absl::Seconds(deadline_s));
  if (!reply.ok()) return Failure(absl::StrCat("map request to ", server), reply.status());
  return WriteMap(*reply, png, absl::GetFlag(FLAGS_json), "");
}

// Rewrites the PNG (and JSON) each time the server sends a map, until
// --count maps have come (0: until the server ends the watch or the
// program is interrupted).
int RunWatch() {
  const std::string server = absl::GetFlag(FLAGS_server);
  const std::string png = absl::GetFlag(FLAGS_png);
  if (server.empty()) return UsageError("--server: required");
  if (png.empty()) return UsageError("--png: required");
  const int count = absl::GetFlag(FLAGS_count);
  if (count < 0) return UsageError(absl::StrCat("--count: must be >= 0, got ", count));
  absl::StatusOr<v1::MapRequest> request = RequestFromFlags();
  if (!request.ok()) return UsageError(std::string(request.status().message()));

  absl::StatusOr<std::unique_ptr<TerrainMapClient>> client = TerrainMapClient::Connect(server);
  if (!client.ok()) {
    return UsageError(absl::StrCat("--server: ", client.status().message()));
  }
  std::unique_ptr<ElevationMapWatch> watch = (*client)->WatchElevationMap(*request);
  if (absl::Status subscribed = watch->WaitUntilSubscribed(absl::InfiniteDuration());
      !subscribed.ok()) {
    return Failure(absl::StrCat("watch on ", server), subscribed);
  }
  std::cerr << "locus-console: watching; a fresh map as the server stores frames that see the "
               "region (Ctrl-C to stop)"
            << std::endl;
  const std::string json = absl::GetFlag(FLAGS_json);
  for (int received = 0; count == 0 || received < count;) {
    absl::StatusOr<ElevationMapReply> reply = watch->Next(absl::InfiniteDuration());
    if (!reply.ok()) return Failure(absl::StrCat("watch on ", server), reply.status());
    ++received;
    const int exit_code = WriteMap(*reply, png, json, absl::StrCat("[", received, "] "));
    if (exit_code != kExitOk) return exit_code;
  }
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
  if (positional.size() < 2) return UsageError("missing command (expected: map or watch)");
  const std::string command = positional[1];
  if (command != "map" && command != "watch") {
    return UsageError(absl::StrCat("unknown command \"", command, "\" (expected: map or watch)"));
  }
  if (positional.size() > 2) {
    return UsageError(absl::StrCat("unexpected argument \"", positional[2], "\""));
  }
  return command == "map" ? RunMap() : RunWatch();
}

}  // namespace
}  // namespace locus::client

int main(int argc, char** argv) { return locus::client::Main(argc, argv); }
