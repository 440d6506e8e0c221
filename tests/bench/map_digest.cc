// Prints a digest (FNV-1a over every cell's label, elevation, stddev and
// bound) of Locus maps over simulated walks: both scenarios, both policies,
// range noise 0, 2 and 10 cm, foothold and 8 m x 8 m maps, in the map frame
// and turned. Two builds that print the same lines make the same maps bit
// for bit: the check a refactor of core/locus_solver* or core/scanner_model*
// runs against the build before it (run by hand, see tests/bench).

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include "core/locus_solver.h"
#include "core/preprocessed_frame.h"
#include "sensor_bridge/sim/walk.h"

namespace locus {
namespace {

uint64_t Fnv(uint64_t hash, const void* data, std::size_t bytes) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < bytes; ++i) hash = (hash ^ p[i]) * 1099511628211ull;
  return hash;
}

uint64_t Digest(const core::ElevationMap& map) {
  uint64_t hash = 14695981039346656037ull;
  hash = Fnv(hash, map.label.data(), map.label.size());
  hash = Fnv(hash, map.elevation_m.data(), map.elevation_m.size() * sizeof(float));
  hash = Fnv(hash, map.stddev_m.data(), map.stddev_m.size() * sizeof(float));
  hash = Fnv(hash, map.upper_bound_m.data(), map.upper_bound_m.size() * sizeof(float));
  return hash;
}

int Run() {
  const double noises[] = {0.0, 0.02, 0.10};
  int failures = 0;
  for (const sim::Scenario scenario : {sim::Scenario::kObstacleCourse, sim::Scenario::kField}) {
    for (const double noise : noises) {
      sim::SimulatedWalk walk = sim::MakeScenarioWalk(scenario, noise, 5);
      std::vector<core::PreprocessedFrame> frames;
      for (int i = 0; i < 25; ++i) frames.push_back(*core::PreprocessFrame(walk.NextFrame()));
      std::vector<const core::PreprocessedFrame*> newest_first;
      for (auto it = frames.rbegin(); it != frames.rend(); ++it) newest_first.push_back(&*it);
      const Eigen::Vector3d body = frames.back().frame.robot.body_in_world.translation();
      struct Case {
        const char* name;
        double x0, y0, size, resolution;
        double yaw;
      };
      const Case cases[] = {{"foothold", body.x() + 2.5, body.y() - 0.5, 1.0, 0.025, 0.0},
                            {"site", body.x() - 2.0, body.y() - 4.0, 8.0, 0.05, 0.0},
                            {"turned", body.x() + 1.0, body.y() - 1.5, 3.0, 0.03, 0.4}};
      for (const Case& c : cases) {
        for (const core::MapPolicy policy : {core::MapPolicy::kNewest, core::MapPolicy::kFused}) {
          core::MapSpec spec;
          spec.polygon =
              core::Polygon2{{{0.0, 0.0}, {c.size, 0.0}, {c.size, c.size}, {0.0, c.size}}};
          spec.resolution_m = c.resolution;
          spec.map_in_world = core::Pose3::Identity();
          spec.map_in_world.linear() =
              Eigen::AngleAxisd(c.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
          spec.map_in_world.translation() = Eigen::Vector3d(c.x0, c.y0, 0.0);
          spec.policy = policy;
          core::LocusSolverOptions options;
          options.threads = 1;
          const auto map = core::LocusSolver(options).Solve(spec, newest_first);
          if (!map.ok()) {
            std::printf("%s\n", map.status().ToString().c_str());
            ++failures;
            continue;
          }
          std::printf("%-15s noise %.2f %-8s %-6s known %6lld occluded %6lld digest %016llx\n",
                      scenario == sim::Scenario::kField ? "field" : "obstacle-course", noise,
                      c.name, policy == core::MapPolicy::kFused ? "fused" : "newest",
                      static_cast<long long>(map->stats.cells_known),
                      static_cast<long long>(map->stats.cells_occluded),
                      static_cast<unsigned long long>(Digest(*map)));
        }
      }
    }
  }
  return failures == 0 ? 0 : 1;
}

}  // namespace
}  // namespace locus

int main() { return locus::Run(); }
