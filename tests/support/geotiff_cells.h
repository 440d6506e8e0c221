#ifndef LOCUS_TESTS_SUPPORT_GEOTIFF_CELLS_H_
#define LOCUS_TESTS_SUPPORT_GEOTIFF_CELLS_H_

// Reading a map's GeoTIFF back the way a GIS does, for the export tests.

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "client/geotiff_export.h"
#include "core/elevation_map.h"
#include "gdal_priv.h"
#include "gtest/gtest.h"

namespace locus::testing {

struct GdalDatasetCloser {
  void operator()(GDALDataset* dataset) const { GDALClose(GDALDataset::ToHandle(dataset)); }
};

inline std::unique_ptr<GDALDataset, GdalDatasetCloser> OpenGeoTiff(const std::string& path) {
  GDALAllRegister();
  return std::unique_ptr<GDALDataset, GdalDatasetCloser>(
      GDALDataset::Open(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY));
}

// Every pixel of every band, read the way a GIS reads it: the pixel's
// centre through the geotransform gives a place; the map cell there must
// hold the pixel's value.
inline void ExpectEveryCellAtItsPlace(GDALDataset& file, const core::ElevationMap& map,
                                      const Eigen::Vector3d& world_origin_m) {
  const core::GridGeometry& grid = map.grid;
  ASSERT_EQ(file.GetRasterXSize(), grid.cols);
  ASSERT_EQ(file.GetRasterYSize(), grid.rows);
  ASSERT_EQ(file.GetRasterCount(), 4);
  double gt[6];
  ASSERT_EQ(file.GetGeoTransform(gt), CE_None);
  EXPECT_EQ(gt[2], 0.0);
  EXPECT_EQ(gt[4], 0.0);
  EXPECT_LT(gt[5], 0.0) << "north up: y decreases down the rows";

  std::vector<float> band(grid.size());
  for (int b = client::kGeoTiffElevationBand; b <= client::kGeoTiffLabelBand; ++b) {
    ASSERT_EQ(file.GetRasterBand(b)->RasterIO(GF_Read, 0, 0, grid.cols, grid.rows, band.data(),
                                              grid.cols, grid.rows, GDT_Float32, 0, 0),
              CE_None);
    int nodata_set = 0;
    EXPECT_TRUE(std::isnan(file.GetRasterBand(b)->GetNoDataValue(&nodata_set)));
    EXPECT_TRUE(nodata_set);
    for (int line = 0; line < grid.rows; ++line) {
      for (int pixel = 0; pixel < grid.cols; ++pixel) {
        const double x = gt[0] + (pixel + 0.5) * gt[1] - world_origin_m.x();
        const double y = gt[3] + (line + 0.5) * gt[5] - world_origin_m.y();
        const int row = static_cast<int>(std::floor((y - grid.origin_m.y()) / grid.resolution_m));
        const int col = static_cast<int>(std::floor((x - grid.origin_m.x()) / grid.resolution_m));
        ASSERT_TRUE(row >= 0 && row < grid.rows && col >= 0 && col < grid.cols)
            << "pixel " << pixel << ", line " << line << " lies off the map at " << x << ", " << y;
        const std::size_t i = grid.Index(row, col);
        const float value = band[static_cast<std::size_t>(line) * grid.cols + pixel];
        const float height = static_cast<float>(world_origin_m.z());
        float expected = 0.0f;
        switch (b) {
          case client::kGeoTiffElevationBand:
            expected = map.elevation_m[i] + height;
            break;
          case client::kGeoTiffUpperBoundBand:
            expected = map.upper_bound_m[i] + height;
            break;
          case client::kGeoTiffStddevBand:
            expected = map.stddev_m[i];
            break;
          default:
            expected = map.label[i];
            break;
        }
        if (std::isnan(expected)) {
          EXPECT_TRUE(std::isnan(value)) << "band " << b << " row " << row << " col " << col;
        } else {
          EXPECT_EQ(value, expected) << "band " << b << " row " << row << " col " << col;
        }
      }
    }
  }
}

}  // namespace locus::testing

#endif  // LOCUS_TESTS_SUPPORT_GEOTIFF_CELLS_H_
