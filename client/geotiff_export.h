#ifndef LOCUS_CLIENT_GEOTIFF_EXPORT_H_
#define LOCUS_CLIENT_GEOTIFF_EXPORT_H_

// An elevation map as a GeoTIFF that GIS tools (gdalinfo, QGIS) open.

#include <string>

#include "Eigen/Core"
#include "absl/status/status.h"
#include "core/elevation_map.h"

namespace locus::client {

// Where the map's grid lies on the Earth.
struct GeoTiffPlacement {
  // 0: the map frame itself, written as a local engineering coordinate
  // system in metres. Otherwise an EPSG projected coordinate system whose
  // axes are east and north in metres (a UTM zone, say), and the map must be
  // in the world frame, taken as x = east, y = north, z = up.
  int epsg = 0;
  // The world frame's origin in that system: easting, northing and the
  // height added to the elevation and upper-bound bands. Ignored when epsg
  // is 0.
  Eigen::Vector3d world_origin_m = Eigen::Vector3d::Zero();
};

// Band order of the file, 1-based as GDAL counts them.
inline constexpr int kGeoTiffElevationBand = 1;
inline constexpr int kGeoTiffUpperBoundBand = 2;
inline constexpr int kGeoTiffStddevBand = 3;
inline constexpr int kGeoTiffLabelBand = 4;

// Writes `map` to `path` as a four-band Float32 GeoTIFF: elevation, upper
// bound, stddev (metres) and label (0 UNKNOWN, 1 OCCLUDED, 2 KNOWN). North
// up: the file's first row is the grid's last (maximum y). NaN is the
// nodata value, as in the map. `map_in_world_frame` says whether the map's
// frame is the world frame (false: the body frame). INVALID_ARGUMENT naming
// `epsg` for an unknown or non-metric code, or for a body-frame map placed
// on the Earth; FAILED_PRECONDITION naming `path` when it cannot be written.
absl::Status WriteElevationMapGeoTiff(const core::ElevationMap& map, bool map_in_world_frame,
                                      const GeoTiffPlacement& placement, const std::string& path);

}  // namespace locus::client

#endif  // LOCUS_CLIENT_GEOTIFF_EXPORT_H_
