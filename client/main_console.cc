// locus-console: the operator's console.
//
//   locus-console map --server ADDR --frame world|body
//       --polygon "x1,y1;x2,y2;..." --resolution M --png FILE
//       [--json FILE] [--geotiff FILE [--epsg N --world-origin E,N,H]]
//       [--max-images N] [--deadline-s S] [--source-id ID]
//
// asks the server for an elevation map and writes a picture (and a JSON
// summary, and a four-band GeoTIFF for GIS tools; at least one of --png and
// --geotiff).
//
//   locus-console watch ... (the same map flags) [--count N]
//
// subscribes to the region (WatchElevationMap) and rewrites the picture
// (and the JSON) each time the server sends a fresh map, with --terminal
// also redrawing the map and the server's counters in the terminal; exits
// after N maps (0: when the server ends the watch).
//
//   locus-console stats --server ADDR [--interval-s S] [--json FILE]
//
// prints the server's counters (the paper's Table 1, maps and frames shed)
// and their rates, then its state (version, uptime, frames held, the frame
// cache, the queues); --json also writes every GetStats field to FILE.
//
//   locus-console subimages --server ADDR --polygon ... [--band MIN,MAX]
//       [--max-images N] --png FILE
//
// draws, for the newest N frames that see the world-frame region, the whole
// image with the rectangle the Image Queue Manager sends for it.
//
//   locus-console compensation --server ADDR --source-id ID [--png FILE]
//
// prints the source's elevation-error controller and plots its history
// (error and delta_z per step, the paper's Figure 8).
//
// Every command takes the connection flags [--tls_ca FILE] [--tls_cert FILE
// --tls_key FILE] [--token_file FILE] (the token needs role read).
//
// Exit codes: 0 done, 1 the call or a write failed, 2 bad usage.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "client/command_line.h"
#include "client/compensation_plot.h"
#include "client/console_map_output.h"
#include "client/console_stats.h"
#include "client/file_output.h"
#include "client/map_rendering.h"
#include "client/map_request_builder.h"
#include "client/subimage_rendering.h"
#include "client/terminal_map_view.h"
#include "client/terrain_map_client.h"
#include "core/elevation_compensation.h"
#include "program/command_line.h"
#include "program/logging.h"

ABSL_FLAG(std::string, server, "", "Server address, host:port (required)");
ABSL_FLAG(std::string, frame, "",
          "Map frame: world | body (the current body pose) | body_at (a future body pose, "
          "--pose) | custom (any pose, --pose) (required)");
ABSL_FLAG(std::string, pose, "",
          "body_at, custom: the map frame in the world, \"x,y,z,yaw_deg\" (metres, degrees)");
ABSL_FLAG(std::string, policy, "newest", "Map policy: newest | fused");
ABSL_FLAG(std::string, zmin, "",
          "PNG: fixed low end of the colour scale, metres (with --zmax); empty: the map's lowest "
          "KNOWN cell");
ABSL_FLAG(std::string, zmax, "", "PNG: fixed high end of the colour scale, metres");
ABSL_FLAG(std::string, polygon, "",
          "Region of interest in the map frame, metres: \"x1,y1;x2,y2;...\", at least 3 "
          "vertices (required)");
ABSL_FLAG(double, resolution, 0.0, "Cell edge in metres, > 0 (required)");
ABSL_FLAG(std::string, png, "", "Write the rendered map to this PNG file");
ABSL_FLAG(std::string, json, "",
          "map, watch: also write the map's geometry, label counts and statistics to this JSON "
          "file; stats: every field GetStats answers (the second sample)");
ABSL_FLAG(std::string, geotiff, "",
          "Also write the map as a GeoTIFF (bands: elevation, upper bound, stddev, label; "
          "nodata NaN) to this file");
ABSL_FLAG(int32_t, epsg, 0,
          "GeoTIFF: place a world-frame map in this EPSG projected system (metres, east/north); "
          "0: a local system, the map frame itself");
ABSL_FLAG(
    std::string, world_origin, "",
    "GeoTIFF with --epsg: the world frame's origin in that system, \"easting,northing,height\" "
    "(metres; the world frame taken as x east, y north, z up)");
ABSL_FLAG(int32_t, max_images, 0, "Examine at most this many frames, newest first; 0: all");
ABSL_FLAG(double, deadline_s, 30.0, "Deadline of the map request, seconds");
ABSL_FLAG(std::string, source_id, "", "Use only frames of this source; empty: every source");
ABSL_FLAG(bool, terminal, false,
          "watch: also redraw the map (24-bit colour) and the server's counters in the terminal");
ABSL_FLAG(int32_t, terminal_columns, 100, "watch --terminal: widest the map is drawn, characters");
ABSL_FLAG(double, interval_s, 1.0,
          "stats: seconds between the two samples the rates come from; 0: values only");
ABSL_FLAG(std::string, band, "-5,5", "subimages: the region's world z band, \"min,max\" metres");
ABSL_FLAG(int32_t, count, 0,
          "watch: exit after this many maps; 0: until the server ends the watch or Ctrl-C");

namespace locus::client {
namespace {

const std::string& Usage() {
  static const std::string usage = absl::StrCat(
      "locus-console map|watch --server ADDR --frame world|body|body_at|custom [--pose "
      "x,y,z,yaw_deg] "
      "--polygon \"x1,y1;x2,y2;...\" --resolution M (--png FILE | --geotiff FILE) [--json FILE] "
      "[--epsg N --world-origin E,N,H] [--zmin Z --zmax Z] [--policy newest|fused] "
      "[--max-images N] [--source-id ID] [map: --deadline-s S] [watch: --count N --terminal]\n"
      "       locus-console stats --server ADDR [--interval-s S] [--json FILE]\n"
      "       locus-console compensation --server ADDR --source-id ID [--png FILE]\n"
      "       locus-console subimages --server ADDR --polygon ... [--band MIN,MAX] [--max-images "
      "N] "
      "--png FILE\n       connection flags of every command:",
      kClientSecurityUsage);
  return usage;
}

const program::ProgramInfo& Info() {
  static const program::ProgramInfo info{
      .name = "locus-console",
      .usage = Usage(),
      .flag_sources = {"client/main_console.cc", "client/command_line.cc"}};
  return info;
}

int UsageError(const std::string& message) { return program::PrintUsageError(Info(), message); }

// Exit 1, logged as the error event "failed" (what, status).
int Failure(const std::string& what, const absl::Status& status) {
  return program::LogFailure(what, status);
}

// The request the map flags describe; a usage message when they are wrong.
absl::StatusOr<v1::MapRequest> RequestFromFlags() {
  MapRequestFlags flags;
  flags.polygon = absl::GetFlag(FLAGS_polygon);
  flags.frame = absl::GetFlag(FLAGS_frame);
  flags.resolution_m = absl::GetFlag(FLAGS_resolution);
  flags.max_images = absl::GetFlag(FLAGS_max_images);
  flags.source_id = absl::GetFlag(FLAGS_source_id);
  flags.pose = absl::GetFlag(FLAGS_pose);
  flags.policy = absl::GetFlag(FLAGS_policy);
  if (flags.frame.empty()) return absl::InvalidArgumentError("--frame: required (world or body)");
  if (flags.polygon.empty()) return absl::InvalidArgumentError("--polygon: required");
  if (flags.resolution_m == 0.0) return absl::InvalidArgumentError("--resolution: required");
  return BuildMapRequest(flags);
}

// --zmin / --zmax: both or neither.
absl::Status SetColourRange(RenderOptions& picture) {
  const std::string zmin = absl::GetFlag(FLAGS_zmin);
  const std::string zmax = absl::GetFlag(FLAGS_zmax);
  if (zmin.empty() && zmax.empty()) return absl::OkStatus();
  double low = 0.0;
  double high = 0.0;
  if (!absl::SimpleAtod(zmin, &low) || !absl::SimpleAtod(zmax, &high) || !std::isfinite(low) ||
      !std::isfinite(high) || !(low < high)) {
    return absl::InvalidArgumentError(
        absl::StrCat("--zmin, --zmax: need both, finite metres with zmin < zmax, got \"", zmin,
                     "\", \"", zmax, "\""));
  }
  picture.min_elevation_m = static_cast<float>(low);
  picture.max_elevation_m = static_cast<float>(high);
  return absl::OkStatus();
}

// `terminal`: the map is also drawn in the terminal, so no file is needed.
absl::StatusOr<MapOutputs> OutputsFromFlags(const v1::MapRequest& request, bool terminal) {
  MapOutputs outputs{
      absl::GetFlag(FLAGS_png), absl::GetFlag(FLAGS_json), absl::GetFlag(FLAGS_geotiff), {}, {}};
  if (absl::Status status = SetColourRange(outputs.picture); !status.ok()) return status;
  for (const v1::Point2& vertex : request.polygon()) {
    outputs.picture.region_m.emplace_back(vertex.x_m(), vertex.y_m());
  }
  if (outputs.png.empty() && outputs.geotiff.empty() && !terminal) {
    return absl::InvalidArgumentError(
        "--png or --geotiff (or, for watch, --terminal): at least one is required");
  }
  outputs.placement.epsg = absl::GetFlag(FLAGS_epsg);
  const std::string world_origin = absl::GetFlag(FLAGS_world_origin);
  if (outputs.placement.epsg < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("--epsg: must be >= 0, got ", outputs.placement.epsg));
  }
  if ((outputs.placement.epsg != 0 || !world_origin.empty()) && outputs.geotiff.empty()) {
    return absl::InvalidArgumentError("--epsg, --world-origin: only with --geotiff");
  }
  if (outputs.placement.epsg != 0 && absl::GetFlag(FLAGS_frame) != "world") {
    return absl::InvalidArgumentError(absl::StrCat(
        "--epsg: ", outputs.placement.epsg,
        " places the map on the Earth, which needs --frame world (a body-frame map moves with the "
        "robot)"));
  }
  if (!world_origin.empty()) {
    if (outputs.placement.epsg == 0) {
      return absl::InvalidArgumentError("--world-origin: needs --epsg (the system it is in)");
    }
    absl::StatusOr<Eigen::Vector3d> origin = ParseWorldOrigin(world_origin);
    if (!origin.ok()) return origin.status();
    outputs.placement.world_origin_m = *origin;
  }
  return outputs;
}

// Writes the files of `reply` and prints its one-line summary; exit code.
int WriteMap(const ElevationMapReply& reply, const MapOutputs& outputs,
             const std::optional<MapPose2>& robot, const std::string& prefix) {
  absl::StatusOr<std::string> summary = WriteMapFiles(reply, outputs, robot);
  if (!summary.ok()) return Failure("writing the map", summary.status());
  std::cout << prefix << *summary << "\n" << std::flush;
  return kExitOk;
}

int RunMap() {
  const std::string server = absl::GetFlag(FLAGS_server);
  if (server.empty()) return UsageError("--server: required");
  const double deadline_s = absl::GetFlag(FLAGS_deadline_s);
  if (!std::isfinite(deadline_s) || deadline_s <= 0.0) {
    return UsageError(absl::StrCat("--deadline-s: must be > 0, got ", deadline_s));
  }
  absl::StatusOr<v1::MapRequest> request = RequestFromFlags();
  if (!request.ok()) return UsageError(std::string(request.status().message()));
  absl::StatusOr<MapOutputs> outputs = OutputsFromFlags(*request, /*terminal=*/false);
  if (!outputs.ok()) return UsageError(std::string(outputs.status().message()));

  absl::StatusOr<std::unique_ptr<TerrainMapClient>> client = ConnectWithFlags(server);
  if (!client.ok()) return UsageError(std::string(client.status().message()));
  absl::StatusOr<ElevationMapReply> reply =
      (*client)->GetElevationMap(*request, absl::Seconds(deadline_s));
  if (!reply.ok()) return Failure(absl::StrCat("map request to ", server), reply.status());
  return WriteMap(*reply, *outputs, RobotInMap(**client, *request), "");
}

// Rewrites the files each time the server sends a map, until
// --count maps have come (0: until the server ends the watch or the
// program is interrupted).
int RunWatch() {
  const std::string server = absl::GetFlag(FLAGS_server);
  if (server.empty()) return UsageError("--server: required");
  const int count = absl::GetFlag(FLAGS_count);
  if (count < 0) return UsageError(absl::StrCat("--count: must be >= 0, got ", count));
  absl::StatusOr<v1::MapRequest> request = RequestFromFlags();
  if (!request.ok()) return UsageError(std::string(request.status().message()));
  const bool terminal = absl::GetFlag(FLAGS_terminal);
  const int columns = absl::GetFlag(FLAGS_terminal_columns);
  if (columns < 1)
    return UsageError(absl::StrCat("--terminal-columns: must be >= 1, got ", columns));
  absl::StatusOr<MapOutputs> outputs = OutputsFromFlags(*request, terminal);
  if (!outputs.ok()) return UsageError(std::string(outputs.status().message()));

  absl::StatusOr<std::unique_ptr<TerrainMapClient>> client = ConnectWithFlags(server);
  if (!client.ok()) return UsageError(std::string(client.status().message()));
  std::unique_ptr<ElevationMapWatch> watch = (*client)->WatchElevationMap(*request);
  if (absl::Status subscribed = watch->WaitUntilSubscribed(absl::InfiniteDuration());
      !subscribed.ok()) {
    return Failure(absl::StrCat("watch on ", server), subscribed);
  }
  program::Log(program::LogLevel::kInfo, "watching",
               {{"server", server},
                {"message",
                 "a fresh map as the server stores frames that see the region (Ctrl-C to stop)"}});
  for (int received = 0; count == 0 || received < count;) {
    absl::StatusOr<ElevationMapReply> reply = watch->Next(absl::InfiniteDuration());
    if (!reply.ok()) return Failure(absl::StrCat("watch on ", server), reply.status());
    ++received;
    const std::optional<MapPose2> robot = RobotInMap(**client, *request);
    if (terminal) {
      RenderOptions view_options = outputs->picture;
      view_options.robot = robot;
      absl::StatusOr<std::string> view = TerminalMapView(reply->map, view_options, columns);
      if (!view.ok()) return Failure("drawing the map", view.status());
      absl::StatusOr<v1::Stats> stats = (*client)->GetStats(absl::Seconds(5));
      std::cout << kTerminalRedraw << *view
                << (stats.ok() ? FormatStatsTable(*stats, *stats, 0.0) : "(no counters)\n");
    }
    const int exit_code = WriteMap(*reply, *outputs, robot, absl::StrCat("[", received, "] "));
    if (exit_code != kExitOk) return exit_code;
  }
  return kExitOk;
}

int RunStats() {
  const std::string server = absl::GetFlag(FLAGS_server);
  if (server.empty()) return UsageError("--server: required");
  const double interval_s = absl::GetFlag(FLAGS_interval_s);
  if (!std::isfinite(interval_s) || interval_s < 0.0 || interval_s > 3600.0) {
    return UsageError(absl::StrCat("--interval-s: must be in [0, 3600], got ", interval_s));
  }
  absl::StatusOr<std::unique_ptr<TerrainMapClient>> client = ConnectWithFlags(server);
  if (!client.ok()) return UsageError(std::string(client.status().message()));
  absl::StatusOr<v1::Stats> before = (*client)->GetStats(absl::Seconds(10));
  if (!before.ok()) return Failure(absl::StrCat("stats from ", server), before.status());
  absl::StatusOr<v1::Stats> after = before;
  const absl::Time start = absl::Now();
  if (interval_s > 0.0) {
    absl::SleepFor(absl::Seconds(interval_s));
    after = (*client)->GetStats(absl::Seconds(10));
    if (!after.ok()) return Failure(absl::StrCat("stats from ", server), after.status());
  }
  const double measured_s = interval_s > 0.0 ? absl::ToDoubleSeconds(absl::Now() - start) : 0.0;
  std::cout << FormatStatsTable(*before, *after, measured_s) << FormatServerState(*after)
            << std::flush;
  if (const std::string json = absl::GetFlag(FLAGS_json); !json.empty()) {
    const std::string text = StatsToJson(*after) + "\n";
    if (absl::Status written = WriteFileBytes(json, text.data(), text.size()); !written.ok()) {
      return Failure(absl::StrCat("writing --json ", json), written);
    }
  }
  return kExitOk;
}

// "min,max" metres.
absl::StatusOr<v1::ElevationBand> ParseBand(const std::string& text) {
  const std::vector<std::string> parts = absl::StrSplit(text, ',');
  double low = 0.0;
  double high = 0.0;
  if (parts.size() != 2 || !absl::SimpleAtod(parts[0], &low) ||
      !absl::SimpleAtod(parts[1], &high) || !std::isfinite(low) || !std::isfinite(high) ||
      !(low < high)) {
    return absl::InvalidArgumentError(
        absl::StrCat("--band: expected \"min,max\" metres with min < max, got \"", text, "\""));
  }
  v1::ElevationBand band;
  band.set_min_m(low);
  band.set_max_m(high);
  return band;
}

int RunSubimages() {
  const std::string server = absl::GetFlag(FLAGS_server);
  const std::string png = absl::GetFlag(FLAGS_png);
  if (server.empty()) return UsageError("--server: required");
  if (png.empty()) return UsageError("--png: required");
  const int panels = absl::GetFlag(FLAGS_max_images) == 0 ? 4 : absl::GetFlag(FLAGS_max_images);
  if (panels < 1) return UsageError(absl::StrCat("--max-images: must be >= 0, got ", panels));
  v1::SubimageRequest request;
  absl::StatusOr<std::vector<v1::Point2>> polygon = ParsePolygonFlag(absl::GetFlag(FLAGS_polygon));
  if (!polygon.ok()) return UsageError(std::string(polygon.status().message()));
  for (const v1::Point2& vertex : *polygon) *request.add_polygon_world() = vertex;
  absl::StatusOr<v1::ElevationBand> band = ParseBand(absl::GetFlag(FLAGS_band));
  if (!band.ok()) return UsageError(std::string(band.status().message()));
  *request.mutable_band() = *band;
  request.set_max_images(static_cast<uint32_t>(panels));
  request.set_source_id(absl::GetFlag(FLAGS_source_id));

  absl::StatusOr<std::unique_ptr<TerrainMapClient>> client = ConnectWithFlags(server);
  if (!client.ok()) return UsageError(std::string(client.status().message()));
  absl::StatusOr<std::vector<core::Subimage>> subimages =
      (*client)->GetSubimages(request, absl::Seconds(absl::GetFlag(FLAGS_deadline_s)));
  if (!subimages.ok()) return Failure(absl::StrCat("subimages from ", server), subimages.status());
  if (subimages->empty()) {
    return Failure(absl::StrCat("subimages from ", server),
                   absl::NotFoundError("no stored frame sees the region"));
  }
  if (absl::Status status = WriteSubimagesPng(*subimages, panels, png); !status.ok()) {
    return Failure(absl::StrCat("writing --png ", png), status);
  }
  for (const core::Subimage& s : *subimages) {
    std::cout << absl::StrFormat("%s frame %d: rows %d+%d, cols %d+%d of %dx%d\n", s.source_id,
                                 s.frame_id, s.rect.row_offset, s.rect.rows, s.rect.col_offset,
                                 s.rect.cols, s.scanner.rows, s.scanner.cols);
  }
  std::cout << "-> " << png << "\n" << std::flush;
  return kExitOk;
}

// The source's elevation-error controller: a summary, and with --png its
// history plotted (the paper's Figure 8).
int RunCompensation() {
  const std::string server = absl::GetFlag(FLAGS_server);
  const std::string source_id = absl::GetFlag(FLAGS_source_id);
  if (server.empty()) return UsageError("--server: required");
  if (source_id.empty()) return UsageError("--source-id: required");
  absl::StatusOr<std::unique_ptr<TerrainMapClient>> client = ConnectWithFlags(server);
  if (!client.ok()) return UsageError(std::string(client.status().message()));
  v1::CompensationRequest request;
  request.set_source_id(source_id);
  absl::StatusOr<v1::Compensation> compensation = (*client)->GetCompensation(request);
  if (!compensation.ok()) {
    return Failure(absl::StrCat("compensation from ", server), compensation.status());
  }
  std::cout << absl::StrFormat(
      "%s: %s loop, k_p %g, k_i %g, delta_z %+.4f m, %d steps (last %d), mean error of the last "
      "%d %+.4f m\n",
      compensation->source_id(), compensation->enabled() ? "closed" : "open",
      compensation->gain_proportional(), compensation->gain_integral(), compensation->delta_z_m(),
      compensation->steps(), compensation->last_step(),
      std::min(compensation->history_size(), core::kMeanErrorWindowSteps),
      compensation->mean_error_m());
  const std::string png = absl::GetFlag(FLAGS_png);
  if (!png.empty()) {
    if (absl::Status written = WriteCompensationPng(*compensation, png); !written.ok()) {
      return Failure(absl::StrCat("writing --png ", png), written);
    }
    std::cout << "-> " << png << "\n";
  }
  std::cout << std::flush;
  return kExitOk;
}

int Main(int argc, char** argv) {
  const std::vector<std::string> positional = program::ParseProgramCommandLine(argc, argv, Info());
  constexpr char kCommands[] = "(expected: map, watch, stats, subimages or compensation)";
  if (positional.empty()) return UsageError(absl::StrCat("missing command ", kCommands));
  const std::string& command = positional[0];
  if (positional.size() > 1) {
    return UsageError(absl::StrCat("unexpected argument \"", positional[1], "\""));
  }
  if (command == "map") return RunMap();
  if (command == "watch") return RunWatch();
  if (command == "stats") return RunStats();
  if (command == "subimages") return RunSubimages();
  if (command == "compensation") return RunCompensation();
  return UsageError(absl::StrCat("unknown command \"", command, "\" ", kCommands));
}

}  // namespace
}  // namespace locus::client

int main(int argc, char** argv) { return locus::client::Main(argc, argv); }
