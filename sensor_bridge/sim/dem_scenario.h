#ifndef LOCUS_SENSOR_BRIDGE_SIM_DEM_SCENARIO_H_
#define LOCUS_SENSOR_BRIDGE_SIM_DEM_SCENARIO_H_

// `--scenario dem:FILE`: the simulator's walk over a real elevation model.
// The model is read by ReadDemGrid (a GeoTIFF through GDAL, or a .npy),
// rescaled as declared, and its bilinear interpolant is the ground truth.
// The walk starts kDemStartWestOfCentreM west of the raster's centre,
// heading east (+x) across it, heights re-centred to 0 under the start.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "sensor_bridge/sim/dem_terrain.h"
#include "sensor_bridge/sim/height_field.h"
#include "sensor_bridge/sim/walk.h"

namespace locus::sim {

inline constexpr double kDemStartWestOfCentreM = 5.0;

struct DemScenarioOptions {
  std::string path;
  // Simulated metres per metre of the model, horizontally (applied to the
  // georeference's pixel size; a .npy, or a raster without one, counts 1 m
  // per sample) and vertically. > 0.
  double horizontal_scale = 1.0;
  double vertical_scale = 1.0;
  // The ground's albedo, in [0, 1]: `albedo` everywhere unless
  // `albedo_path` names a raster of the DEM's size holding the albedo of
  // each sample (a terrain-type map, e.g. 0.1 asphalt, 0.3 grass, 0.6
  // gravel), interpolated bilinearly like the heights.
  double albedo = 1.0;
  std::string albedo_path;
};

struct DemScenario {
  std::shared_ptr<const HeightField> terrain;
  // Empty for an albedo of 1 everywhere.
  std::function<double(double x_m, double y_m)> albedo;
};

// The options the flags give as text: `scale` "H" or "H,V" (--dem-scale;
// V defaults to H) and `reflectance` a number (a constant albedo) or a
// raster's path (--dem-reflectance). INVALID_ARGUMENT naming --dem-scale
// when it is not one or two numbers.
absl::StatusOr<DemScenarioOptions> DemScenarioOptionsFromFlags(std::string path,
                                                               std::string_view scale,
                                                               std::string_view reflectance);

// ReadDemGrid's errors; INVALID_ARGUMENT naming --dem-scale for scales that
// are not finite and > 0, --dem-reflectance for an albedo outside [0, 1]
// or an albedo raster of another size than the DEM.
absl::StatusOr<DemScenario> LoadDemScenario(const DemScenarioOptions& options);

// The walk over it (default walk options, range noise `noise_sigma_m`, the
// noise seed derived from `seed` as for the built-in scenarios).
SimulatedWalk MakeDemWalk(const DemScenario& scenario, double noise_sigma_m, uint64_t seed,
                          std::string source_id);

}  // namespace locus::sim

#endif  // LOCUS_SENSOR_BRIDGE_SIM_DEM_SCENARIO_H_
