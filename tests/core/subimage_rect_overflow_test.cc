// SubimageRect works in doubles up to the clipped rectangle: a degenerate
// scanner (a field of view so small that a pixel is wider than any number)
// or a huge margin never overflows an int, and the rectangle stays inside
// the image. Built with UBSan (float-cast-overflow included), which aborts
// the test on the overflow itself.

#include <limits>

#include "core/subimage.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace locus::core {
namespace {

// A 2 x 2 m region 4-6 m straight ahead of a sensor at the origin.
RegionPrism PrismAhead() {
  RegionPrism prism;
  prism.polygon.vertices_m = {{4.0, -1.0}, {6.0, -1.0}, {6.0, 1.0}, {4.0, 1.0}};
  prism.band = ElevationBand{-1.0, 1.0};
  return prism;
}

void ExpectInsideImage(const PixelRect& rect, const ScannerModel& scanner) {
  if (rect.empty()) return;
  EXPECT_GE(rect.row_offset, 0);
  EXPECT_GE(rect.col_offset, 0);
  EXPECT_LE(rect.row_offset + rect.rows, scanner.rows);
  EXPECT_LE(rect.col_offset + rect.cols, scanner.cols);
}

TEST(SubimageRectOverflow, TinyFieldsOfViewGiveARectangleInsideTheImage) {
  for (const double fov_rad : {5e-324, 1e-300, 1e-12}) {
    SCOPED_TRACE(fov_rad);
    ScannerModel azimuth_only;
    azimuth_only.azimuth_fov_rad = fov_rad;
    ExpectInsideImage(SubimageRect(azimuth_only, Pose3::Identity(), PrismAhead()), azimuth_only);
    ScannerModel both = azimuth_only;
    both.elevation_fov_rad = fov_rad;
    ExpectInsideImage(SubimageRect(both, Pose3::Identity(), PrismAhead()), both);
  }
}

TEST(SubimageRectOverflow, HugeMarginIsClippedToTheImage) {
  const ScannerModel scanner;
  SubimageOptions options;
  options.margin_px = std::numeric_limits<int>::max();
  const PixelRect rect = SubimageRect(scanner, Pose3::Identity(), PrismAhead(), options);
  EXPECT_EQ(rect, (PixelRect{0, 0, scanner.rows, scanner.cols}));
}

}  // namespace
}  // namespace locus::core
