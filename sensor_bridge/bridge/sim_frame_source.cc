#include "sensor_bridge/bridge/sim_frame_source.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <utility>

#include "absl/strings/str_cat.h"

namespace locus::bridge {

absl::StatusOr<std::unique_ptr<SimFrameSource>> SimFrameSource::Create(
    const SimSourceOptions& options) {
  if (options.steps < 0) {
    return absl::InvalidArgumentError(absl::StrCat("--steps: must be >= 0, got ", options.steps));
  }
  if (!std::isfinite(options.noise_sigma_m) || options.noise_sigma_m < 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("--noise-m: must be finite and >= 0, got ", options.noise_sigma_m));
  }
  if (options.start_time_ns < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("--start_time_ns: must be >= 0, got ", options.start_time_ns));
  }
  if (options.step_period_ns <= 0 || options.step_period_ns > kMaxSimStepPeriodNs) {
    return absl::InvalidArgumentError(absl::StrCat("--step_period_s: must be in (0, ",
                                                   kMaxSimStepPeriodNs / 1'000'000'000, "] s, got ",
                                                   options.step_period_ns * 1e-9));
  }
  if (options.steps > 0 &&
      (std::numeric_limits<int64_t>::max() - options.start_time_ns) / options.step_period_ns <
          options.steps - 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("--start_time_ns: ", options.start_time_ns, " plus ", options.steps - 1,
                     " steps of ", options.step_period_ns, " ns is past INT64_MAX"));
  }
  return std::unique_ptr<SimFrameSource>(new SimFrameSource(options));
}

std::string DefaultSimSourceId(sim::Scenario scenario, uint64_t seed) {
  const std::string_view name = sim::ScenarioName(scenario);
  return absl::StrCat("sim-", absl::string_view(name.data(), name.size()), "-s", seed);
}

std::string DefaultDemSourceId(std::string_view path, uint64_t seed) {
  // The seed's suffix stays whole however long the file's name.
  const std::string suffix = absl::StrCat("-s", seed);
  std::string id = SourceIdFromName("sim-dem-", std::filesystem::path(path).stem().string());
  id.resize(std::min(id.size(), core::kMaxSourceIdLength - suffix.size()));
  return id + suffix;
}

namespace {

sim::SimulatedWalk MakeWalk(const SimSourceOptions& options) {
  if (options.dem.has_value()) {
    return sim::MakeDemWalk(*options.dem, options.noise_sigma_m, options.seed,
                            options.source_id.empty()
                                ? DefaultDemSourceId(options.dem_name, options.seed)
                                : options.source_id);
  }
  return sim::MakeScenarioWalk(options.scenario, options.noise_sigma_m, options.seed,
                               options.source_id.empty()
                                   ? DefaultSimSourceId(options.scenario, options.seed)
                                   : options.source_id);
}

}  // namespace

SimFrameSource::SimFrameSource(const SimSourceOptions& options)
    : options_(options),
      walk_(MakeWalk(options)),
      first_acquired_ns_(options.start_time_ns != 0 ? options.start_time_ns
                                                    : walk_.options().start_time_ns) {}

absl::Status SimFrameSource::SkipFrames(int64_t frames) {
  if (frames < 0) return absl::InvalidArgumentError(absl::StrCat("frames: ", frames, " < 0"));
  const int64_t skip = std::min<int64_t>(frames, options_.steps - produced_);
  walk_.Skip(static_cast<uint64_t>(skip));
  produced_ += static_cast<int>(skip);
  return absl::OkStatus();
}

absl::StatusOr<std::optional<core::RangeFrame>> SimFrameSource::Next() {
  if (produced_ >= options_.steps) return std::nullopt;
  core::RangeFrame frame = walk_.NextFrame();
  frame.acquired_ns =
      first_acquired_ns_ + static_cast<int64_t>(frame.frame_id - 1) * options_.step_period_ns;
  ++produced_;
  return std::optional<core::RangeFrame>(std::move(frame));
}

}  // namespace locus::bridge
