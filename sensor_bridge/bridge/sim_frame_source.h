#ifndef LOCUS_SENSOR_BRIDGE_BRIDGE_SIM_FRAME_SOURCE_H_
#define LOCUS_SENSOR_BRIDGE_BRIDGE_SIM_FRAME_SOURCE_H_

// Synthetic images: the simulator's walk over a terrain with known truth.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "core/range_frame.h"
#include "sensor_bridge/bridge/frame_source.h"
#include "sensor_bridge/sim/dem_scenario.h"
#include "sensor_bridge/sim/terrains.h"
#include "sensor_bridge/sim/walk.h"

namespace locus::bridge {

struct SimSourceOptions {
  sim::Scenario scenario = sim::Scenario::kObstacleCourse;
  // When set (--scenario dem:FILE), the walk is over this model instead of
  // `scenario` (sim::MakeDemWalk).
  std::optional<sim::DemScenario> dem;
  std::string dem_name;        // the model's file name, for the default source id
  int steps = 10;              // frames to produce, one per body move
  double noise_sigma_m = 0.0;  // range noise, one sigma, metres
  uint64_t seed = 1;           // terrain and noise; the run is a function of it
  // Empty: DefaultSimSourceId(scenario, seed) (for a DEM,
  // DefaultDemSourceId(dem_name, seed)), so that runs over different terrains
  // never share (source_id, frame_id) keys.
  std::string source_id;
  // acquired_ns of the first frame, ns since the Unix epoch (the frames
  // after it keep the walk's period); 0: the simulator's fixed epoch
  // (sim::kDefaultWalkEpochNs), so that a run repeats bit for bit. A later
  // walk over the same ground needs a later start: newest first, a map
  // takes the frames of the newest walk, not a mix of walks by source id.
  int64_t start_time_ns = 0;
  // Between frames' acquired_ns, > 0; the walk's own (sim::WalkOptions, 2 s)
  // by default. A replay faster than the robot walks (a soak's 8 Hz) with a
  // period to match keeps its walks' times apart: the next walk's frames
  // all newer.
  int64_t step_period_ns = sim::WalkOptions{}.step_period_ns;
};

// A robot's step takes seconds; an hour bounds what a walk's times can mean.
inline constexpr int64_t kMaxSimStepPeriodNs = 3'600'000'000'000;

// "sim-<scenario>-s<seed>", e.g. "sim-obstacle-course-s1".
std::string DefaultSimSourceId(sim::Scenario scenario, uint64_t seed);
// "sim-dem-<file name without folders and extension>-s<seed>", characters a
// source id cannot hold replaced by '_' (e.g. "sim-dem-swiss_hinwil_2m-s1").
std::string DefaultDemSourceId(std::string_view path, uint64_t seed);

class SimFrameSource : public FrameSource {
 public:
  // INVALID_ARGUMENT naming --steps / --noise-m / --start_time_ns /
  // --step_period_s for steps < 0, a noise that is not finite and >= 0, a
  // start < 0, a period <= 0 or past kMaxSimStepPeriodNs, or a last frame's
  // time past INT64_MAX.
  static absl::StatusOr<std::unique_ptr<SimFrameSource>> Create(const SimSourceOptions& options);

  // One frame per step (frame_id 1, 2, ...), then nullopt.
  absl::StatusOr<std::optional<core::RangeFrame>> Next() override;
  // Moves the walk on without acquiring (cheap: no ray casting); the frames
  // after are those an unbroken run makes.
  absl::Status SkipFrames(int64_t frames) override;

 private:
  explicit SimFrameSource(const SimSourceOptions& options);

  SimSourceOptions options_;
  sim::SimulatedWalk walk_;
  int64_t first_acquired_ns_;
  int produced_ = 0;
};

}  // namespace locus::bridge

#endif  // LOCUS_SENSOR_BRIDGE_BRIDGE_SIM_FRAME_SOURCE_H_
