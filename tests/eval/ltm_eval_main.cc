// locus_ltm_eval: measures the Local Terrain Mapper against the simulator's
// ground truth (issue 4) and prints the table with PASS/FAIL per target.
//
//   locus_ltm_eval [--frames=N] [--seed=S] [--data_dir=DIR] [--scenarios=a,b]
//                  [--noises_m=0,0.02,0.1] [--strict]
//
// Scenarios: obstacle-course, field, creases, terraces, and the real DEMs
// dem-hinwil, dem-leonhard and dem-hinwil-steep (only when
// DIR/dem/swiss_hinwil_2m.tif, resp. swiss_leonhardstrasse_2m_dsm.tif exist; DIR defaults to
// ../shared/data, the rescale is printed). Range noise (one sigma) 0, 0.02 and 0.10 m unless
// --noises_m says otherwise; methods locus-newest, locus-fused and the Kalman baseline.
// Exits 0 whatever the figures (a measuring tool) unless --strict, when a
// failed target exits 1. Usage errors exit 2.

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <tuple>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "program/command_line.h"
#include "tests/eval/ltm_evaluation.h"

ABSL_FLAG(int32_t, frames, locus::eval::EvalOptions{}.frames,
          "frames of the walk (at least the first map round's)");
ABSL_FLAG(uint64_t, seed, locus::eval::EvalOptions{}.seed, "seed of the terrain and the noise");
ABSL_FLAG(std::string, data_dir, "../shared/data", "folder holding dem/ with the real DEMs");
ABSL_FLAG(std::string, scenarios,
          "obstacle-course,field,creases,terraces,dem-hinwil,dem-leonhard,dem-hinwil-steep",
          "scenarios to run, comma-separated");
ABSL_FLAG(std::string, noises_m, "0,0.02,0.1",
          "range noise (one sigma, metres in [0, 1]) of each run, comma-separated");
ABSL_FLAG(bool, strict, false, "exit 1 when a target fails");

namespace {

const locus::program::ProgramInfo& Info() {
  static const locus::program::ProgramInfo info{
      .name = "locus_ltm_eval",
      .usage =
          "locus_ltm_eval [--frames=N] [--seed=S] [--data_dir=DIR] [--noises_m=0,0.02,0.1] "
          "[--scenarios=a,b] [--strict]",
      .flag_sources = {"tests/eval/ltm_eval_main.cc"}};
  return info;
}

int Usage(const std::string& message) { return locus::program::PrintUsageError(Info(), message); }

}  // namespace

int main(int argc, char** argv) {
  using locus::eval::EvalOptions;
  using locus::eval::EvalRow;
  using locus::eval::EvalScenario;
  if (const std::vector<std::string> args =
          locus::program::ParseProgramCommandLine(argc, argv, Info());
      !args.empty()) {
    return Usage(absl::StrCat("unexpected argument ", args[0]));
  }
  EvalOptions options;
  options.frames = absl::GetFlag(FLAGS_frames);
  if (options.frames < options.first_request) {
    return Usage(absl::StrCat("--frames: want an integer >= ", options.first_request));
  }
  options.seed = absl::GetFlag(FLAGS_seed);
  const std::string data_dir = absl::GetFlag(FLAGS_data_dir);
  const std::vector<std::string> wanted =
      absl::StrSplit(absl::GetFlag(FLAGS_scenarios), ',', absl::SkipEmpty());
  std::vector<double> noises_m;
  for (const absl::string_view noise :
       absl::StrSplit(absl::GetFlag(FLAGS_noises_m), ',', absl::SkipEmpty())) {
    double noise_m = 0.0;
    if (!absl::SimpleAtod(noise, &noise_m) || !(noise_m >= 0.0 && noise_m <= 1.0)) {
      return Usage("--noises_m: want metres in [0, 1], comma-separated");
    }
    noises_m.push_back(noise_m);
  }
  const bool strict = absl::GetFlag(FLAGS_strict);
  const auto wants = [&wanted](const std::string& name) {
    for (const std::string& w : wanted) {
      if (w == name) return true;
    }
    return false;
  };

  std::vector<EvalScenario> scenarios;
  if (wants("obstacle-course"))
    scenarios.push_back(locus::eval::ObstacleCourseScenario(options.seed));
  if (wants("field")) scenarios.push_back(locus::eval::RollingFieldScenario(options.seed));
  if (wants("creases")) scenarios.push_back(locus::eval::CreaseFieldScenario(options.seed));
  if (wants("terraces")) scenarios.push_back(locus::eval::TerracedSlopeScenario());
  for (const auto& [name, file, make] :
       {std::tuple{"dem-hinwil", "swiss_hinwil_2m.tif", &locus::eval::HinwilDemScenario},
        std::tuple{"dem-leonhard", "swiss_leonhardstrasse_2m_dsm.tif",
                   &locus::eval::LeonhardstrasseDemScenario},
        std::tuple{"dem-hinwil-steep", "swiss_hinwil_2m.tif",
                   &locus::eval::HinwilSteepDemScenario}}) {
    if (!wants(name)) continue;
    const std::string path = data_dir + "/dem/" + file;
    if (std::filesystem::exists(path)) {
      absl::StatusOr<EvalScenario> dem = make(path);
      if (!dem.ok()) {
        std::fprintf(stderr, "locus_ltm_eval: %s\n", dem.status().ToString().c_str());
        return 1;
      }
      scenarios.push_back(*std::move(dem));
    } else {
      std::printf("(no %s: the real-DEM scenario is skipped)\n", path.c_str());
    }
  }

  std::printf(
      "Walk: %d frames, 0.5 m steps heading +x from the origin, seed %lu; map rounds "
      "after frame %d and every %d frames, all frames so far, newest first, WORLD frame:\n"
      "  region %.0f m x %.0f m at %.0f cm from %.1f m ahead; footholds 1 m x 1 m at 2.5 cm;"
      "\n  agreement on the last %d rounds: %.0f m square at 10 cm (WORLD) vs 2 cm (WORLD) "
      "and vs 10 cm BODY_AT (future pose, yaw 90 deg).\n",
      options.frames, static_cast<unsigned long>(options.seed), options.first_request,
      options.request_every, options.region_length_m, options.region_width_m,
      100 * options.region_resolution_m, options.region_ahead_m, options.agreement_rounds,
      options.agreement_side_m);
  std::vector<EvalRow> rows;
  for (const EvalScenario& scenario : scenarios) {
    std::printf("scenario %s: %s\n", scenario.name.c_str(), scenario.description.c_str());
    for (const double noise : noises_m) {
      EvalOptions run = options;
      run.noise_sigma_m = noise;
      const auto start = std::chrono::steady_clock::now();
      absl::StatusOr<std::vector<EvalRow>> result = locus::eval::RunEvaluation(scenario, run);
      if (!result.ok()) {
        std::fprintf(stderr, "locus_ltm_eval: %s: %s\n", scenario.name.c_str(),
                     result.status().ToString().c_str());
        return 1;
      }
      std::printf("  noise %.2f m: %.1f s\n", noise,
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      std::fflush(stdout);
      rows.insert(rows.end(), result->begin(), result->end());
    }
  }
  std::printf(
      "\nRMS over KNOWN cells not within one cell of a >10 cm jump (excl: those left out); "
      "cover%%: KNOWN share of cells some examined frame truly sees (seen); falseK%%: share of "
      "truly occluded cells (in view, seen by none: occl) KNOWN with |error| > 3 stddev "
      "(occl_K: KNOWN at all); bounds%%: OCCLUDED cells (OCCL) whose truth <= bound + 3 sigma_r "
      "|ray_z| (noise 0: + 1 cm); agree%%: coincident points KNOWN in both maps within "
      "sqrt(s1^2+s2^2); ms: solver compute time per map.\n\n");
  const std::string table = locus::eval::FormatTable(rows);
  std::fputs(table.c_str(), stdout);
  std::printf(
      "\nCalibration: share of KNOWN cells (those of the RMS; all>: every KNOWN cell) whose "
      "|error| exceeds 1, 2, 3 stddevs (a Gaussian: 31.73%%, 4.55%%, 0.27%%), per round (frames "
      "so far) and over the run:\n\n");
  std::fputs(locus::eval::FormatCalibrationTable(rows).c_str(), stdout);
  bool all_pass = true;
  for (const EvalRow& row : rows) {
    const EvalRow* newest = nullptr;
    for (const EvalRow& other : rows) {
      if (other.scenario == row.scenario && other.noise_sigma_m == row.noise_sigma_m &&
          other.method == locus::eval::Method::kLocusNewest) {
        newest = &other;
      }
    }
    for (const auto& check : locus::eval::CheckTargets(row, newest)) {
      if (check.applicable && !check.pass) all_pass = false;
    }
  }
  std::printf("\n%s\n", all_pass ? "all targets PASS" : "some targets FAIL");
  return strict && !all_pass ? 1 : 0;
}
