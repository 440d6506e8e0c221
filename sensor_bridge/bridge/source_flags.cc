#include "sensor_bridge/bridge/source_flags.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/time/time.h"
#include "core/pose.h"
#include "sensor_bridge/bridge/device_frame_source.h"
#include "sensor_bridge/bridge/frame_log.h"
#include "sensor_bridge/bridge/log_frame_source.h"
#include "sensor_bridge/bridge/png_frame_source.h"
#include "sensor_bridge/bridge/recording_frame_source.h"
#include "sensor_bridge/bridge/server_calibration.h"
#include "sensor_bridge/bridge/sim_frame_source.h"
#include "sensor_bridge/device/tcp_scanner_driver.h"
#include "sensor_bridge/sim/dem_scenario.h"
#include "sensor_bridge/sim/scanner_simulator.h"
#include "sensor_bridge/sim/terrains.h"

ABSL_FLAG(std::string, source, "sim", "Frame source: sim | log | device | png");
ABSL_FLAG(std::string, scenario, "",
          "sim: simulated terrain, obstacle-course | field | dem:FILE (a GeoTIFF or .npy "
          "elevation model; required)");
ABSL_FLAG(std::string, dem_scale, "1",
          "sim, dem: H[,V]: simulated metres per metre of the model, horizontally (of the "
          "GeoTIFF's pixel size; a .npy counts 1 m a sample) and vertically (default: H)");
ABSL_FLAG(std::string, dem_reflectance, "1",
          "sim, dem: the ground's albedo in [0, 1], or a raster of the DEM's size holding each "
          "sample's (a terrain-type map)");
ABSL_FLAG(int32_t, steps, 0, "sim: frames to send, one per body move, >= 1 (required)");
ABSL_FLAG(double, noise_m, 0.0, "sim: simulated range noise, one sigma, metres, >= 0");
ABSL_FLAG(uint64_t, seed, 1, "sim: seed of the simulated terrain and noise");
ABSL_FLAG(int64_t, start_time_ns, 0,
          "sim: acquired_ns of the first frame, ns since the Unix epoch (a later walk over the "
          "same ground: a later start); 0: the simulator's fixed 2024-01-01T00:00:00Z, so a run "
          "repeats bit for bit");
ABSL_FLAG(double, step_period_s, 2.0,
          "sim: seconds between frames' acquisition times (the robot's step period), > 0 and at "
          "most an hour; a replay at --rate-hz R with a period of 1/R keeps its frames' times "
          "apart from the next walk's");
ABSL_FLAG(std::string, source_id, "",
          "sim, device, png: tag frames with this source id; empty: sim-<scenario>-s<seed>, "
          "scanner, png-<dir name>");
ABSL_FLAG(std::string, log, "", "log: the frame log to replay (written by --record)");
ABSL_FLAG(
    std::string, rate, "recorded",
    "log: recorded (frames as far apart as their acquisition times) | max (as fast as acked)");
ABSL_FLAG(std::string, device, "",
          "device: HOST:PORT of the scanner's acquisition unit (raw frames over TCP)");
ABSL_FLAG(int64_t, max_frames, 0, "device: stop after this many frames; 0: until stopped");
ABSL_FLAG(std::string, sensor_in_body, "",
          "device: the scanner's mount, x,y,z,roll,pitch,yaw (metres, radians); empty: the "
          "default mount (0.5,0,1.5 pitched down 55 degrees)");
ABSL_FLAG(
    double, device_timeout_s, 0.0,
    "device: give up after this long without a whole frame, seconds; 0: never (reconnect on)");
ABSL_FLAG(std::string, dir, "",
          "png: the data set's directory (16-bit PNG range and reflectance images, frames.csv)");
ABSL_FLAG(std::string, calibration, "server",
          "sim, device: tag frames with the scanner-to-body calibration the server holds for "
          "the source (server: asked at the start and on each reconnect, the source's own until "
          "the server has one) or always the source's own (local: the simulator's mount, "
          "--sensor-in-body)");
ABSL_FLAG(std::string, record, "",
          "Also write every frame sent to this frame log (replay it with --source log --log FILE)");

namespace locus::bridge {

const char kSourceUsage[] =
    "--source sim --scenario obstacle-course|field|dem:FILE [--dem-scale H[,V]] "
    "[--dem-reflectance A|FILE] --steps N [--noise-m S] [--seed K] "
    "[--source-id ID] [--start-time-ns T] [--step-period-s P] | "
    "--source log --log FILE [--rate recorded|max] | --source device "
    "--device HOST:PORT [--max-frames N] [--sensor-in-body X,Y,Z,R,P,Y] [--source-id ID] | "
    "--source png --dir DIR [--source-id ID]; "
    "[--calibration server|local] [--record FILE]";

namespace {

// --scenario dem:FILE with --dem-scale and --dem-reflectance.
absl::StatusOr<sim::DemScenario> LoadDemFromFlags(const std::string& path) {
  absl::StatusOr<sim::DemScenarioOptions> options = sim::DemScenarioOptionsFromFlags(
      path, absl::GetFlag(FLAGS_dem_scale), absl::GetFlag(FLAGS_dem_reflectance));
  if (!options.ok()) return options.status();
  return sim::LoadDemScenario(*options);
}

absl::StatusOr<std::unique_ptr<FrameSource>> MakeSimSource() {
  const std::string scenario_name = absl::GetFlag(FLAGS_scenario);
  if (scenario_name.empty()) {
    return absl::InvalidArgumentError("--scenario: required (obstacle-course, field or dem:FILE)");
  }
  SimSourceOptions options;
  if (absl::StartsWith(scenario_name, "dem:")) {
    options.dem_name = scenario_name.substr(4);
    absl::StatusOr<sim::DemScenario> dem = LoadDemFromFlags(options.dem_name);
    if (!dem.ok()) return dem.status();
    options.dem = *std::move(dem);
  } else {
    absl::StatusOr<sim::Scenario> scenario = sim::ParseScenario(scenario_name);
    if (!scenario.ok()) return scenario.status();
    options.scenario = *scenario;
  }
  options.steps = absl::GetFlag(FLAGS_steps);
  if (options.steps < 1) {
    return absl::InvalidArgumentError(absl::StrCat("--steps: required, >= 1, got ", options.steps));
  }
  options.noise_sigma_m = absl::GetFlag(FLAGS_noise_m);
  options.seed = absl::GetFlag(FLAGS_seed);
  options.start_time_ns = absl::GetFlag(FLAGS_start_time_ns);
  const double step_period_s = absl::GetFlag(FLAGS_step_period_s);
  if (!(step_period_s > 0.0)) {  // NaN too, which no rounding below could carry
    return absl::InvalidArgumentError(
        absl::StrCat("--step_period_s: must be > 0, got ", step_period_s));
  }
  // Past the bound SimFrameSource::Create refuses, but not past int64_t.
  options.step_period_ns = std::llround(std::min(step_period_s, 1e10) * 1e9);
  options.source_id = absl::GetFlag(FLAGS_source_id);
  absl::StatusOr<std::unique_ptr<SimFrameSource>> source = SimFrameSource::Create(options);
  if (!source.ok()) return source.status();
  return std::unique_ptr<FrameSource>(*std::move(source));
}

absl::StatusOr<std::unique_ptr<FrameSource>> MakeLogSource() {
  const std::string path = absl::GetFlag(FLAGS_log);
  if (path.empty()) return absl::InvalidArgumentError("--log: required with --source log");
  absl::StatusOr<ReplayRate> rate = ParseReplayRate(absl::GetFlag(FLAGS_rate));
  if (!rate.ok()) return rate.status();
  absl::StatusOr<std::unique_ptr<LogFrameSource>> source = LogFrameSource::Open(path, *rate);
  if (!source.ok()) return source.status();
  return std::unique_ptr<FrameSource>(*std::move(source));
}

// "x,y,z,roll,pitch,yaw" (metres, radians); empty: the simulator's mount.
absl::StatusOr<core::Pose3> ParseSensorInBody(const std::string& text) {
  if (text.empty()) return sim::DefaultSensorInBody();
  const std::vector<std::string> parts = absl::StrSplit(text, ',');
  double v[6];
  if (parts.size() != 6) {
    return absl::InvalidArgumentError(
        absl::StrCat("--sensor-in-body: \"", text, "\" is not x,y,z,roll,pitch,yaw"));
  }
  for (int i = 0; i < 6; ++i) {
    if (!absl::SimpleAtod(parts[i], &v[i]) || !std::isfinite(v[i])) {
      return absl::InvalidArgumentError(
          absl::StrCat("--sensor-in-body: \"", parts[i], "\" is not a finite number"));
    }
  }
  return core::PoseFromTranslationRpy(Eigen::Vector3d(v[0], v[1], v[2]), v[3], v[4], v[5]);
}

absl::StatusOr<std::unique_ptr<FrameSource>> MakeDeviceSource() {
  device::TcpScannerOptions driver_options;
  driver_options.address = absl::GetFlag(FLAGS_device);
  if (driver_options.address.empty()) {
    return absl::InvalidArgumentError("--device: required with --source device (HOST:PORT)");
  }
  const double timeout_s = absl::GetFlag(FLAGS_device_timeout_s);
  if (!(timeout_s >= 0.0) || !std::isfinite(timeout_s)) {
    return absl::InvalidArgumentError(
        absl::StrCat("--device-timeout-s: must be >= 0 (0: never give up), got ", timeout_s));
  }
  if (timeout_s > 0.0) driver_options.give_up_after = absl::Seconds(timeout_s);
  driver_options.on_problem = [](const absl::Status& problem, absl::Duration wait) {
    std::cout << "device: " << problem.message() << "; reconnecting in "
              << absl::FormatDuration(wait) << "\n";
    std::cout.flush();
  };
  absl::StatusOr<std::unique_ptr<device::TcpScannerDriver>> driver =
      device::TcpScannerDriver::Create(driver_options);
  if (!driver.ok()) return driver.status();
  DeviceSourceOptions options;
  if (const std::string id = absl::GetFlag(FLAGS_source_id); !id.empty()) options.source_id = id;
  absl::StatusOr<core::Pose3> mount = ParseSensorInBody(absl::GetFlag(FLAGS_sensor_in_body));
  if (!mount.ok()) return mount.status();
  options.sensor_in_body = *mount;
  options.max_frames = absl::GetFlag(FLAGS_max_frames);
  options.on_invalid_frame = [](const absl::Status& problem) {
    std::cout << "device: " << problem.message() << "\n";
    std::cout.flush();
  };
  absl::StatusOr<std::unique_ptr<DeviceFrameSource>> source =
      DeviceFrameSource::Create(*std::move(driver), std::move(options));
  if (!source.ok()) return source.status();
  return std::unique_ptr<FrameSource>(*std::move(source));
}

absl::StatusOr<std::unique_ptr<FrameSource>> MakePngSource() {
  const std::string dir = absl::GetFlag(FLAGS_dir);
  if (dir.empty()) return absl::InvalidArgumentError("--dir: required with --source png");
  absl::StatusOr<std::unique_ptr<PngFrameSource>> source =
      PngFrameSource::Open(dir, absl::GetFlag(FLAGS_source_id));
  if (!source.ok()) return source.status();
  return std::unique_ptr<FrameSource>(*std::move(source));
}

absl::StatusOr<std::unique_ptr<FrameSource>> MakeNamedSource() {
  const std::string source = absl::GetFlag(FLAGS_source);
  if (source == "sim") return MakeSimSource();
  if (source == "log") return MakeLogSource();
  if (source == "device") return MakeDeviceSource();
  if (source == "png") return MakePngSource();
  return absl::InvalidArgumentError(
      absl::StrCat("--source: \"", source, "\" is not one of sim, log, device, png"));
}

}  // namespace

std::string SourceKeyFromFlags() {
  const std::string source = absl::GetFlag(FLAGS_source);
  std::string key = absl::StrCat("source=", source, " source_id=", absl::GetFlag(FLAGS_source_id));
  if (source == "sim") {
    absl::StrAppend(&key, " scenario=", absl::GetFlag(FLAGS_scenario),
                    " seed=", absl::GetFlag(FLAGS_seed), " noise_m=", absl::GetFlag(FLAGS_noise_m));
  } else if (source == "log") {
    absl::StrAppend(&key, " log=", absl::GetFlag(FLAGS_log));
  } else if (source == "device") {
    absl::StrAppend(&key, " device=", absl::GetFlag(FLAGS_device));
  }
  return key;
}

bool SourceIsSimulatedWalk() { return absl::GetFlag(FLAGS_source) == "sim"; }

namespace {

// The id the sim or device source tags its frames with.
absl::StatusOr<std::string> TaggedSourceIdFromFlags() {
  if (std::string id = absl::GetFlag(FLAGS_source_id); !id.empty()) return id;
  if (absl::GetFlag(FLAGS_source) == "device") return DeviceSourceOptions().source_id;
  const std::string scenario = absl::GetFlag(FLAGS_scenario);
  const uint64_t seed = absl::GetFlag(FLAGS_seed);
  if (absl::StartsWith(scenario, "dem:")) return DefaultDemSourceId(scenario.substr(4), seed);
  absl::StatusOr<sim::Scenario> parsed = sim::ParseScenario(scenario);
  if (!parsed.ok()) return parsed.status();
  return DefaultSimSourceId(*parsed, seed);
}

}  // namespace

absl::StatusOr<std::shared_ptr<ServerCalibration>> CalibrationFromFlags(std::string* note) {
  const std::string mode = absl::GetFlag(FLAGS_calibration);
  if (mode != "server" && mode != "local") {
    return absl::InvalidArgumentError(
        absl::StrCat("--calibration: \"", mode, "\" is not one of server, local"));
  }
  const std::string source = absl::GetFlag(FLAGS_source);
  if (source == "log" || source == "png") {
    *note = absl::StrCat("each frame's own, as the ", source == "log" ? "log" : "data set",
                         " gives it (--source ", source, ")");
    return nullptr;
  }
  if (mode == "local") {
    *note = "the source's own (--calibration local)";
    return nullptr;
  }
  absl::StatusOr<std::string> id = TaggedSourceIdFromFlags();
  if (!id.ok()) return id.status();
  *note = absl::StrCat("the source's own until the server's for ", *id, " is known");
  return std::make_shared<ServerCalibration>(*id);
}

absl::StatusOr<std::unique_ptr<FrameSource>> MakeSourceFromFlags(
    std::shared_ptr<const ServerCalibration> calibration) {
  absl::StatusOr<std::unique_ptr<FrameSource>> source = MakeNamedSource();
  if (!source.ok()) return source.status();
  if (calibration != nullptr) {
    source = std::unique_ptr<FrameSource>(
        new CalibratedFrameSource(*std::move(source), std::move(calibration)));
  }
  const std::string record = absl::GetFlag(FLAGS_record);
  if (record.empty()) return source;
  if (record == absl::GetFlag(FLAGS_log) && absl::GetFlag(FLAGS_source) == "log") {
    return absl::InvalidArgumentError("--record: must not be the --log being replayed");
  }
  absl::StatusOr<std::unique_ptr<FrameLogWriter>> log = FrameLogWriter::Create(record);
  if (!log.ok()) return log.status();
  return std::unique_ptr<FrameSource>(
      new RecordingFrameSource(*std::move(source), *std::move(log)));
}

}  // namespace locus::bridge
