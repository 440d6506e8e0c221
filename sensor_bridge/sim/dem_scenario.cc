#include "sensor_bridge/sim/dem_scenario.h"

#include <cmath>
#include <utility>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"

namespace locus::sim {
namespace {

absl::Status ValidateScales(const DemScenarioOptions& options) {
  for (const double scale : {options.horizontal_scale, options.vertical_scale}) {
    if (!(std::isfinite(scale) && scale > 0.0)) {
      return absl::InvalidArgumentError(
          absl::StrCat("--dem-scale: scales must be finite and > 0, got ", options.horizontal_scale,
                       ",", options.vertical_scale));
    }
  }
  if (!(options.albedo >= 0.0 && options.albedo <= 1.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("--dem-reflectance: an albedo in [0, 1], got ", options.albedo));
  }
  return absl::OkStatus();
}

// The albedo raster as a field over the terrain's grid (same samples, same
// placement), for bilinear lookup.
absl::StatusOr<std::shared_ptr<const HeightField>> AlbedoField(const std::string& path,
                                                               const HeightField& terrain) {
  absl::StatusOr<DemGrid> grid = ReadDemGrid(path);
  if (!grid.ok()) return grid.status();
  if (grid->rows != terrain.rows() || grid->cols != terrain.cols()) {
    return absl::InvalidArgumentError(absl::StrCat("--dem-reflectance: ", path, " is ", grid->rows,
                                                   " x ", grid->cols, ", the DEM ", terrain.rows(),
                                                   " x ", terrain.cols()));
  }
  std::vector<float> albedo(grid->values.size());
  for (int r = 0; r < grid->rows; ++r) {
    for (int c = 0; c < grid->cols; ++c) {
      const double a = grid->values[static_cast<std::size_t>(grid->rows - 1 - r) * grid->cols + c];
      if (!(a >= 0.0 && a <= 1.0)) {
        return absl::InvalidArgumentError(absl::StrCat("--dem-reflectance: ", path, ": albedo ", a,
                                                       " at image row ", grid->rows - 1 - r,
                                                       ", col ", c, " is outside [0, 1]"));
      }
      albedo[static_cast<std::size_t>(r) * grid->cols + c] = static_cast<float>(a);
    }
  }
  absl::StatusOr<HeightField> field =
      HeightField::Create(terrain.origin_m(), terrain.resolution_m(), terrain.rows(),
                          terrain.cols(), std::move(albedo));
  if (!field.ok()) return field.status();
  return std::make_shared<const HeightField>(*std::move(field));
}

}  // namespace

absl::StatusOr<DemScenarioOptions> DemScenarioOptionsFromFlags(std::string path,
                                                               std::string_view scale,
                                                               std::string_view reflectance) {
  DemScenarioOptions options;
  options.path = std::move(path);
  const std::vector<absl::string_view> parts =
      absl::StrSplit(absl::string_view(scale.data(), scale.size()), ',');
  if (parts.size() > 2 || !absl::SimpleAtod(parts.front(), &options.horizontal_scale) ||
      !absl::SimpleAtod(parts.back(), &options.vertical_scale)) {
    return absl::InvalidArgumentError(absl::StrCat("--dem-scale: \"",
                                                   absl::string_view(scale.data(), scale.size()),
                                                   "\" is not H or H,V (two numbers)"));
  }
  if (!absl::SimpleAtod(absl::string_view(reflectance.data(), reflectance.size()),
                        &options.albedo)) {
    options.albedo_path = std::string(reflectance);
  }
  return options;
}

absl::StatusOr<DemScenario> LoadDemScenario(const DemScenarioOptions& options) {
  if (absl::Status valid = ValidateScales(options); !valid.ok()) return valid;
  absl::StatusOr<DemGrid> grid = ReadDemGrid(options.path);
  if (!grid.ok()) return grid.status();
  DemTerrainOptions terrain_options;
  terrain_options.pixel_size_m = grid->pixel_size_m.value_or(1.0) * options.horizontal_scale;
  terrain_options.vertical_scale = options.vertical_scale;
  terrain_options.centre_offset_m = Eigen::Vector2d(kDemStartWestOfCentreM, 0.0);
  absl::StatusOr<HeightField> terrain = DemTerrainFromGrid(*grid, terrain_options, options.path);
  if (!terrain.ok()) return terrain.status();
  DemScenario scenario;
  scenario.terrain = std::make_shared<const HeightField>(*std::move(terrain));
  if (!options.albedo_path.empty()) {
    absl::StatusOr<std::shared_ptr<const HeightField>> field =
        AlbedoField(options.albedo_path, *scenario.terrain);
    if (!field.ok()) return field.status();
    scenario.albedo = [field = *std::move(field)](double x, double y) {
      return field->HeightAt(x, y);
    };
  } else if (options.albedo != 1.0) {
    scenario.albedo = [albedo = options.albedo](double, double) { return albedo; };
  }
  return scenario;
}

SimulatedWalk MakeDemWalk(const DemScenario& scenario, double noise_sigma_m, uint64_t seed,
                          std::string source_id) {
  ScannerSimOptions scanner;
  scanner.range_noise_sigma_m = noise_sigma_m;
  scanner.albedo = scenario.albedo;
  return MakeScenarioWalk(scenario.terrain, std::move(scanner), seed, std::move(source_id));
}

}  // namespace locus::sim
