#ifndef LOCUS_SENSOR_BRIDGE_SIM_DEM_TERRAIN_H_
#define LOCUS_SENSOR_BRIDGE_SIM_DEM_TERRAIN_H_

#include <optional>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "absl/status/statusor.h"
#include "sensor_bridge/sim/height_field.h"

namespace locus::sim {

// How a real elevation model becomes simulator terrain. The model's grid is
// read as a HeightField whose samples are `pixel_size_m` apart, heights
// multiplied by `vertical_scale`, then re-centred: the horizontal centre of
// the raster (plus `centre_offset_m`) lands on `start_xy_m`, and the height
// there becomes 0. Declare the rescale wherever a figure is reported, e.g.
// swiss_hinwil_2m.tif (2 m pixels) read at 0.2 m with heights x 0.1: the
// same shapes at a tenth of the size.
//
// Orientation: image column c runs east along world +x; image row 0 is the
// north edge, so world +y (north) runs up the image and HeightField row r is
// image row (rows - 1 - r).
struct DemTerrainOptions {
  double pixel_size_m = 0.2;    // simulated spacing of the raster's samples
  double vertical_scale = 0.1;  // simulated metres per metre of the model
  // Raster centre offset (simulated metres, world x-y) from start_xy_m:
  // e.g. (15, 0) puts the start 15 m west of the centre, so a walk heading
  // +x crosses the middle of the model.
  Eigen::Vector2d centre_offset_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d start_xy_m = Eigen::Vector2d::Zero();
};

// A raster of elevations (or of any per-sample value) as a file holds it.
struct DemGrid {
  int rows = 0;
  int cols = 0;
  // Row-major, image rows: row 0 is the north edge.
  std::vector<double> values;
  // The sample spacing its georeference declares (metres, square pixels);
  // nullopt without one (a .npy, a TIFF without a geotransform).
  std::optional<double> pixel_size_m;
};

// Reads band 1 of a raster: a file named *.npy as a NumPy array
// (npy_grid.h), anything else through GDAL (a GeoTIFF, or any raster GDAL
// reads) with its geotransform's pixel size. Errors name the file:
//  * NOT_FOUND when it cannot be opened as a raster;
//  * INVALID_ARGUMENT for 8-bit samples (a picture, not a model), a
//    rotated or non-square georeference, a raster smaller than 2 x 2, or a
//    no-data sample (GDAL's no-data value, or not finite), naming its row
//    and column.
absl::StatusOr<DemGrid> ReadDemGrid(const std::string& path);

// The terrain a grid makes under `options` (above; the grid's own pixel
// size is not used: options.pixel_size_m is the simulated spacing).
// INVALID_ARGUMENT naming `name` (the file) when the options are not finite
// with pixel_size_m > 0 and vertical_scale > 0.
absl::StatusOr<HeightField> DemTerrainFromGrid(const DemGrid& grid,
                                               const DemTerrainOptions& options,
                                               const std::string& name);

// ReadDemGrid then DemTerrainFromGrid: a real elevation model as terrain.
absl::StatusOr<HeightField> LoadDemTerrain(const std::string& path,
                                           const DemTerrainOptions& options = {});

}  // namespace locus::sim

#endif  // LOCUS_SENSOR_BRIDGE_SIM_DEM_TERRAIN_H_
