// The paper's Figure 8 through the real programs: a 371-step simulated walk
// (sensor_bridge/sim/drift_walk.h: the scanner's range drifting 1 cm per
// degree F over a 30 F swing, a reflectance bias changing with the ground's
// material, noise growing at grazing incidence on slopes up to 15 degrees)
// streamed to the real locus-server, each step's feet reported; open loop
// for the first 150 steps, closed loop (default gains) after. The mean error
// drifts beyond 10 cm open loop; closed loop the mean absolute error of the
// last 100 steps is at most 2 cm, while the feet's scatter about each step's
// mean (the range noise) stays. The real locus-console plots the run.
//
// LOCUS_FIGURE8_PNG=path keeps a copy of the plot (the README's picture).

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "client/frame_uploader.h"
#include "client/terrain_map_client.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "opencv2/imgcodecs.hpp"
#include "tests/integration/child_process.h"
#include "tests/integration/drift_walk_steps.h"
#include "tests/integration/server_process.h"
#include "tests/support/status_matchers.h"

namespace locus {
namespace {

using ::locus::testing::IsOk;

constexpr char kSource[] = "sim";
constexpr int kOpenLoopSteps = 150;
constexpr int kWindowSteps = 100;

double Mean(const std::vector<double>& values) {
  double sum = 0.0;
  for (double v : values) sum += v;
  return values.empty() ? NAN : sum / values.size();
}

double StdDev(const std::vector<double>& values) {
  const double mean = Mean(values);
  double sum = 0.0;
  for (double v : values) sum += (v - mean) * (v - mean);
  return values.size() < 2 ? NAN : std::sqrt(sum / (values.size() - 1));
}

// The feet's spread about their step's mean: the range noise in a step.
double FootScatter(const v1::ReportFootContactsResponse& reply) {
  std::vector<double> errors;
  for (double e : reply.elevation_error_m()) {
    if (std::isfinite(e)) errors.push_back(e);
  }
  return StdDev(errors);
}

TEST(Figure8Compensation, ClosedLoopRemovesTheDriftOpenLoopShows) {
  const std::string dir = testing::MakeTempDir();
  const std::string log = dir + "/programs.log";
  auto server = testing::ServerProcess::Start(LOCUS_SERVER_PATH, "memory", dir, log);
  ASSERT_THAT(server, IsOk());
  auto client = client::TerrainMapClient::Connect(server->address());
  ASSERT_THAT(client, IsOk());
  ASSERT_THAT((*client)->WaitForReady(absl::Seconds(10)), IsOk());
  auto uploader = client::FrameUploader::Open(**client);
  ASSERT_THAT(uploader, IsOk());

  const sim::DriftWalkOptions options;  // 371 steps, the paper's drifts
  sim::DriftWalk walk(options, kSource);
  std::vector<double> open_scatter, closed_scatter;
  const absl::Time start = absl::Now();
  for (int step = 1; step <= options.steps; ++step) {
    if (step == kOpenLoopSteps + 1) {
      ASSERT_THAT(testing::SetClosedLoop(**client, kSource, true), IsOk());
    }
    absl::StatusOr<v1::ReportFootContactsResponse> reply =
        testing::TakeDriftStep(walk, **uploader, **client, kSource);
    ASSERT_THAT(reply, IsOk()) << "step " << step;
    // The rear feet stand where only frames of a few steps back looked.
    ASSERT_GE(reply->accepted(), step > 6 ? 4u : 1u) << "step " << step;
    const double scatter = FootScatter(*reply);
    if (step <= kOpenLoopSteps) open_scatter.push_back(scatter);
    if (step > options.steps - kWindowSteps) closed_scatter.push_back(scatter);
  }
  ASSERT_THAT((*uploader)->Close(), IsOk());
  const double walk_s = absl::ToDoubleSeconds(absl::Now() - start);

  v1::CompensationRequest request;
  request.set_source_id(kSource);
  absl::StatusOr<v1::Compensation> state = (*client)->GetCompensation(request);
  ASSERT_THAT(state, IsOk());
  ASSERT_EQ(state->history_size(), options.steps);
  std::vector<double> errors;
  for (const v1::CompensationStep& step : state->history()) errors.push_back(step.error_m());

  // Open loop: the largest mean error of 10 steps in a row.
  double open_drift_m = 0.0;
  for (int i = 0; i + 10 <= kOpenLoopSteps; ++i) {
    const std::vector<double> ten(errors.begin() + i, errors.begin() + i + 10);
    open_drift_m = std::max(open_drift_m, std::abs(Mean(ten)));
  }
  // Closed loop: the last 100 steps.
  const std::vector<double> last(errors.end() - kWindowSteps, errors.end());
  std::vector<double> absolute;
  for (double e : last) absolute.push_back(std::abs(e));
  const double closed_mae_m = Mean(absolute);
  std::cout << absl::StrFormat(
      "Figure 8 (%d steps, %.1f s): open-loop drift (largest 10-step mean error, steps 1-%d) "
      "%.3f m; closed-loop mean absolute error of the last %d steps %.4f m (mean %+.4f m, step "
      "stddev %.4f m); feet's scatter about their step's mean %.4f m open loop, %.4f m closed "
      "loop; delta_z at the end %+.4f m\n",
      options.steps, walk_s, kOpenLoopSteps, open_drift_m, kWindowSteps, closed_mae_m, Mean(last),
      StdDev(last), Mean(open_scatter), Mean(closed_scatter), state->delta_z_m());
  EXPECT_GT(open_drift_m, 0.10);
  EXPECT_LE(closed_mae_m, 0.02);
  EXPECT_GT(Mean(closed_scatter), 0.7 * Mean(open_scatter));
  EXPECT_GT(Mean(closed_scatter), 0.005);

  // The operator's plot of the run, by the real console.
  const std::string png = dir + "/figure8.png";
  auto code = testing::RunProgram(
      LOCUS_CONSOLE_PATH,
      {"compensation", "--server", server->address(), "--source-id", kSource, "--png", png}, log,
      absl::Seconds(60));
  ASSERT_THAT(code, IsOk());
  EXPECT_EQ(*code, 0);
  const cv::Mat plot = cv::imread(png);
  EXPECT_EQ(plot.cols, 960);
  EXPECT_EQ(plot.rows, 420);
  if (const char* keep = std::getenv("LOCUS_FIGURE8_PNG"); keep != nullptr && !plot.empty()) {
    std::filesystem::copy_file(png, keep, std::filesystem::copy_options::overwrite_existing);
  }
  EXPECT_THAT(server->Stop(), IsOk());
  testing::KeepForALookIfFailed(dir, log, HasFailure());
}

}  // namespace
}  // namespace locus
