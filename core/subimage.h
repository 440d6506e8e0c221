#ifndef LOCUS_CORE_SUBIMAGE_H_
#define LOCUS_CORE_SUBIMAGE_H_

#include <cstdint>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "core/locus_solver.h"  // ElevationBand
#include "core/polygon.h"
#include "core/pose.h"
#include "core/preprocessed_frame.h"
#include "core/scanner_model.h"

namespace locus::core {

// A region of interest: the prism of a polygon and an elevation band, both
// in a region frame placed in the world (identity: the world frame itself;
// a map's frame for the Local Terrain Mapper).
struct RegionPrism {
  Polygon2 polygon;    // region frame x-y, metres
  ElevationBand band;  // region frame z, metres
  Pose3 region_in_world = Pose3::Identity();
};

// OK for a valid polygon (ValidatePolygon, naming `polygon_field`), a
// valid band (ValidateElevationBand, naming `band_field`) and a valid pose.
absl::Status ValidateRegionPrism(const RegionPrism& prism, absl::string_view polygon_field,
                                 absl::string_view band_field);

// A rectangle of whole pixels of an image: rows [row_offset, row_offset +
// rows) and cols [col_offset, col_offset + cols). Empty when rows or cols
// is 0 (then the offsets are 0 too).
struct PixelRect {
  int row_offset = 0;
  int col_offset = 0;
  int rows = 0;
  int cols = 0;

  bool empty() const { return rows <= 0 || cols <= 0; }
  int64_t pixel_count() const { return empty() ? 0 : static_cast<int64_t>(rows) * cols; }
  bool Contains(int row, int col) const {
    return row >= row_offset && row < row_offset + rows && col >= col_offset &&
           col < col_offset + cols;
  }
  bool operator==(const PixelRect& other) const {
    return row_offset == other.row_offset && col_offset == other.col_offset && rows == other.rows &&
           cols == other.cols;
  }
};

struct SubimageOptions {
  // Whole pixels added on every side (then clipped to the image). One
  // covers the far neighbour of a bilinear interpolation at the edge.
  int margin_px = 1;
  // Prism edges project as curves (the image is spherical, not a pinhole):
  // each is followed by chords whose midpoints stray at most this far from
  // it (pixels) and that are at most max_chord_px long.
  double curve_tolerance_px = 0.1;
  double max_chord_px = 8.0;
};

// The smallest rectangle of the image of `scanner` at `sensor_in_world`
// that contains the projection of `prism` (every pixel whose ray meets the
// prism), clipped to the image, widened by options.margin_px; empty when no
// ray of the image meets the prism. Geometry only: no pixel is read.
//
// How: the prism's edges are clipped to a polyhedral cone just wider than
// the field of view (which also removes whatever lies behind the sensor),
// projected as curves followed by short chords, and the chords clipped to
// the image; an image corner whose ray meets the prism (a prism that
// surrounds the view, or the sensor) stretches the rectangle to it. The
// projection's boundary is the image of the edges, so this is exact up to
// the chord tolerance. Costs O(edges x chords), a few microseconds for a
// quadrilateral. The prism must be valid (ValidateRegionPrism).
PixelRect SubimageRect(const ScannerModel& scanner, const Pose3& sensor_in_world,
                       const RegionPrism& prism, const SubimageOptions& options = {});

// A rectangle cut from a preprocessed image, with what it takes to use it
// on its own (what GetSubimages carries).
struct Subimage {
  std::string source_id;
  uint64_t frame_id = 0;
  int64_t acquired_ns = 0;
  PixelRect rect;        // in the full image
  ScannerModel scanner;  // the full image's geometry
  Pose3 sensor_in_world = Pose3::Identity();
  double range_stddev_m = 0.0;
  cv::Mat1f range_m;  // rect.rows x rect.cols, metres, NaN where invalid
  cv::Mat1b edges;    // rect.rows x rect.cols, 255 on a range discontinuity
};

// Copies `rect` (inside the image, not empty) out of `frame`.
Subimage CutSubimage(const PreprocessedFrame& frame, const PixelRect& rect);

}  // namespace locus::core

#endif  // LOCUS_CORE_SUBIMAGE_H_
