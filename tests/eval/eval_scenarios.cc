#include <memory>
#include <string>
#include <utility>

#include "core/status_macros.h"
#include "sensor_bridge/sim/dem_terrain.h"
#include "sensor_bridge/sim/slope_breaks.h"
#include "sensor_bridge/sim/terrains.h"
#include "tests/eval/ltm_evaluation.h"

namespace locus::eval {
namespace {

absl::StatusOr<EvalScenario> DemScenario(const std::string& path, double vertical_scale,
                                         std::string name, std::string description) {
  sim::DemTerrainOptions options;
  options.pixel_size_m = 0.2;
  options.vertical_scale = vertical_scale;
  options.centre_offset_m = Eigen::Vector2d(20.0, 0.0);
  LOCUS_ASSIGN_OR_RETURN(sim::HeightField terrain, sim::LoadDemTerrain(path, options));
  return EvalScenario{std::move(name), std::move(description),
                      std::make_shared<const sim::HeightField>(std::move(terrain))};
}

}  // namespace

EvalScenario ObstacleCourseScenario(uint64_t seed) {
  return {"obstacle-course", "the paper's indoor course, 2 cm truth grid",
          std::make_shared<const sim::HeightField>(sim::MakeObstacleCourse(seed))};
}

EvalScenario RollingFieldScenario(uint64_t seed) {
  return {"field", "rolling outdoor field, 5 cm truth grid",
          std::make_shared<const sim::HeightField>(sim::MakeRollingField(seed))};
}

absl::StatusOr<EvalScenario> HinwilDemScenario(const std::string& path) {
  return DemScenario(path, 0.1, "dem-hinwil",
                     "swiss_hinwil_2m.tif: 2 m pixels read as 0.2 m, heights x 0.1 (1:10), "
                     "bilinear truth, start 20 m west of the centre");
}

absl::StatusOr<EvalScenario> LeonhardstrasseDemScenario(const std::string& path) {
  return DemScenario(path, 0.1, "dem-leonhard",
                     "swiss_leonhardstrasse_2m_dsm.tif: 2 m pixels read as 0.2 m, heights x 0.1 "
                     "(1:10, buildings become blocks), bilinear truth, start 20 m west of the "
                     "centre");
}

absl::StatusOr<EvalScenario> HinwilSteepDemScenario(const std::string& path) {
  return DemScenario(path, 0.3, "dem-hinwil-steep",
                     "swiss_hinwil_2m.tif: 2 m pixels read as 0.2 m, heights x 0.3 (slopes 3x "
                     "steeper than the 1:10 model), bilinear truth, start 20 m west of the "
                     "centre");
}

EvalScenario CreaseFieldScenario(uint64_t seed) {
  return {"creases", "ridges and valleys of two crossing triangle waves, 5 cm truth grid",
          std::make_shared<const sim::HeightField>(sim::MakeCreaseField(seed))};
}

EvalScenario TerracedSlopeScenario() {
  return {"terraces", "terraced slope: 1.2 m treads, 0.3 m risers at 45 deg, 5 cm truth grid",
          std::make_shared<const sim::HeightField>(sim::MakeTerracedSlope())};
}

}  // namespace locus::eval
