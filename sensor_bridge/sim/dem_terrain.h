#ifndef LOCUS_SENSOR_BRIDGE_SIM_DEM_TERRAIN_H_
#define LOCUS_SENSOR_BRIDGE_SIM_DEM_TERRAIN_H_

#include <string>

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

// Reads a single-band Float32 GeoTIFF (or any raster cv::imread reads with
// IMREAD_UNCHANGED as one float channel; the georeference is ignored) into
// terrain. Errors name the file:
//  * NOT_FOUND when the file cannot be read as an image;
//  * INVALID_ARGUMENT when it is not one 32- or 64-bit float channel, is
//    smaller than 2 x 2, holds a non-finite sample (no-data), or the options
//    are not finite with pixel_size_m > 0 and vertical_scale > 0.
absl::StatusOr<HeightField> LoadDemTerrain(const std::string& path,
                                           const DemTerrainOptions& options = {});

}  // namespace locus::sim

#endif  // LOCUS_SENSOR_BRIDGE_SIM_DEM_TERRAIN_H_
