// locus-calibrate: scanner-to-body calibration from the legs (paper,
// section 3), on the simulator's robot.
//
//   locus-calibrate [--positions 60] [--runs 5] [--seed 1] [--noise_m 0.10]
//       [--perturb_m 0.05] [--perturb_deg 2] [--image_px 256]
//       [--server ADDR --source_id ID --apply] [connection flags]
//
// The simulated robot's scanner is mounted off its nominal place (by up to
// --perturb_m and --perturb_deg per axis, drawn from --seed): the truth the
// calibration must find. Each run commands a leg's foot to --positions
// places in view, finds the foot's marker in each reflectance image,
// places it in 3-D from the ranges, and fits sensor_in_body to the legs'
// positions (Umeyama, outliers rejected). Prints each run's fit and RMS
// residual (accuracy), the spread over the runs (precision), and the error
// against the simulator's truth. With --apply, sends the mean fit with
// SetCalibration (the token needs role admin) for --source_id.
//
// Exit codes: 0 done, 1 a run or the call failed, 2 bad usage.

#include <cmath>
#include <iostream>
#include <numbers>
#include <string>
#include <vector>

#include "Eigen/Geometry"
#include "absl/flags/flag.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "client/calibrate/leg_calibration.h"
#include "client/command_line.h"
#include "client/terrain_map_client.h"
#include "program/command_line.h"
#include "proto/calibration_conversions.h"
#include "sensor_bridge/sim/calibration_rig.h"

ABSL_FLAG(int32_t, positions, 60, "Foot positions commanded per run, >= 4");
ABSL_FLAG(int32_t, runs, 5, "Repeated runs (new positions and noise each): the precision");
ABSL_FLAG(uint64_t, seed, 1, "Seed of the mount's perturbation, the positions and the noise");
ABSL_FLAG(double, noise_m, 0.10, "The simulated scanner's range noise, one sigma, metres");
ABSL_FLAG(double, perturb_m, 0.05, "The true mount's offset from nominal, up to, per axis, metres");
ABSL_FLAG(double, perturb_deg, 2.0, "The true mount's turn from nominal, up to, per axis, degrees");
ABSL_FLAG(int32_t, image_px, 256, "The simulated scanner's image side, pixels");
ABSL_FLAG(std::string, server, "", "--apply: the server, host:port");
ABSL_FLAG(std::string, source_id, "sim", "--apply: the source whose calibration is set");
ABSL_FLAG(bool, apply, false, "Send the mean fit with SetCalibration");

namespace locus::calibrate {
namespace {

constexpr char kUsage[] =
    "locus-calibrate [--positions N] [--runs N] [--seed S] [--noise_m M] [--perturb_m M] "
    "[--perturb_deg D] [--image_px N] [--server ADDR --source_id ID --apply] [--tls_ca FILE] "
    "[--tls_cert FILE --tls_key FILE] [--token_file FILE]";

const program::ProgramInfo& Info() {
  static const program::ProgramInfo info{
      .name = "locus-calibrate",
      .usage = kUsage,
      .flag_sources = {"sensor_bridge/bridge/calibrate_main.cc", "client/command_line.cc"}};
  return info;
}

int UsageError(const std::string& message) { return program::PrintUsageError(Info(), message); }

// Exit 1, logged as the error event "failed" (what, status).
int Failure(const std::string& what, const absl::Status& status) {
  return program::LogFailure(what, status);
}

double Degrees(double rad) { return rad * 180.0 / std::numbers::pi; }

// The mean of the runs' fits: translations averaged, rotations by their
// normalised mean quaternion (they differ by fractions of a degree).
core::Pose3 MeanPose(const std::vector<core::Pose3>& poses) {
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Vector4d q = Eigen::Vector4d::Zero();
  const Eigen::Quaterniond first(poses.front().linear());
  for (const core::Pose3& pose : poses) {
    t += pose.translation();
    Eigen::Quaterniond r(pose.linear());
    if (r.dot(first) < 0.0) r.coeffs() = -r.coeffs();
    q += r.coeffs();
  }
  core::Pose3 mean = core::Pose3::Identity();
  mean.translation() = t / poses.size();
  mean.linear() = Eigen::Quaterniond(q.normalized()).toRotationMatrix();
  return mean;
}

int Run() {
  const int positions = absl::GetFlag(FLAGS_positions);
  const int runs = absl::GetFlag(FLAGS_runs);
  const double noise_m = absl::GetFlag(FLAGS_noise_m);
  const int image_px = absl::GetFlag(FLAGS_image_px);
  if (positions < 4) return UsageError(absl::StrCat("--positions: must be >= 4, got ", positions));
  if (runs < 1) return UsageError(absl::StrCat("--runs: must be >= 1, got ", runs));
  if (!(noise_m >= 0.0 && noise_m <= 1.0)) {
    return UsageError(absl::StrCat("--noise_m: must be in [0, 1], got ", noise_m));
  }
  if (image_px < 32 || image_px > 1024) {
    return UsageError(absl::StrCat("--image_px: must be in [32, 1024], got ", image_px));
  }
  if (absl::GetFlag(FLAGS_apply) && absl::GetFlag(FLAGS_server).empty()) {
    return UsageError("--apply: needs --server");
  }
  const uint64_t seed = absl::GetFlag(FLAGS_seed);
  sim::CalibrationRigOptions rig_options;
  rig_options.true_sensor_in_body =
      PerturbedMount(sim::DefaultSensorInBody(), absl::GetFlag(FLAGS_perturb_m),
                     absl::GetFlag(FLAGS_perturb_deg) * std::numbers::pi / 180.0, seed);
  rig_options.range_noise_sigma_m = noise_m;
  rig_options.image_side_px = image_px;

  std::vector<core::Pose3> fits;
  double rms_sum = 0.0;
  for (int run = 0; run < runs; ++run) {
    rig_options.seed = seed * 1000 + run;
    const sim::CalibrationRig rig(rig_options);
    CalibrationOptions options;
    options.positions = positions;
    options.seed = seed * 1000 + run;
    options.detector.marker_radius_m = rig_options.foot_marker_radius_m;
    absl::StatusOr<CalibrationRun> result = CalibrateWithLeg(
        [&rig](const Eigen::Vector3d& foot, uint64_t id) { return rig.FrameWithFootAt(foot, id); },
        options);
    if (!result.ok()) return Failure(absl::StrCat("run ", run + 1), result.status());
    const core::Pose3& fit = result->fit.sensor_in_body;
    fits.push_back(fit);
    rms_sum += result->fit.rms_residual_m;
    const Eigen::Vector3d t = fit.translation();
    std::cout << absl::StrFormat(
        "run %d: feet found %d of %d, kept %d; t = (%.4f, %.4f, %.4f) m; RMS residual %.4f m; "
        "off the truth %.4f m, %.3f deg\n",
        run + 1, result->detected, result->commanded, result->fit.inliers, t.x(), t.y(), t.z(),
        result->fit.rms_residual_m, core::TranslationDistance(fit, rig_options.true_sensor_in_body),
        Degrees(core::RotationAngleBetween(fit, rig_options.true_sensor_in_body)));
  }
  const core::Pose3 mean = MeanPose(fits);
  double spread_m = 0.0, spread_rad = 0.0;
  for (const core::Pose3& fit : fits) {
    spread_m += std::pow(core::TranslationDistance(fit, mean), 2);
    spread_rad += std::pow(core::RotationAngleBetween(fit, mean), 2);
  }
  spread_m = std::sqrt(spread_m / fits.size());
  spread_rad = std::sqrt(spread_rad / fits.size());
  const double accuracy_m = rms_sum / runs;
  std::cout << absl::StrFormat(
      "accuracy (mean RMS residual) %.4f m; precision (RMS spread over %d runs) %.4f m, %.3f deg; "
      "mean fit off the truth %.4f m, %.3f deg\n",
      accuracy_m, runs, spread_m, Degrees(spread_rad),
      core::TranslationDistance(mean, rig_options.true_sensor_in_body),
      Degrees(core::RotationAngleBetween(mean, rig_options.true_sensor_in_body)));
  if (!absl::GetFlag(FLAGS_apply)) return client::kExitOk;

  const std::string server = absl::GetFlag(FLAGS_server);
  absl::StatusOr<std::unique_ptr<client::TerrainMapClient>> client =
      client::ConnectWithFlags(server);
  if (!client.ok()) return UsageError(std::string(client.status().message()));
  v1::SetCalibrationRequest request;
  proto::CalibrationToProto(absl::GetFlag(FLAGS_source_id),
                            {mean, accuracy_m, absl::ToUnixNanos(absl::Now())},
                            request.mutable_calibration());
  absl::StatusOr<v1::Calibration> set = (*client)->SetCalibration(request);
  if (!set.ok()) return Failure(absl::StrCat("SetCalibration on ", server), set.status());
  std::cout << "applied to " << set->source_id() << " on " << server << "\n";
  return client::kExitOk;
}

int Main(int argc, char** argv) {
  const std::vector<std::string> positional = program::ParseProgramCommandLine(argc, argv, Info());
  if (!positional.empty()) {
    return UsageError(absl::StrCat("unexpected argument \"", positional[0], "\""));
  }
  return Run();
}

}  // namespace
}  // namespace locus::calibrate

int main(int argc, char** argv) { return locus::calibrate::Main(argc, argv); }
