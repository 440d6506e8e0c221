#ifndef LOCUS_CORE_PREPROCESSING_KNOWN_REGION_DEFECTS_H_
#define LOCUS_CORE_PREPROCESSING_KNOWN_REGION_DEFECTS_H_

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "opencv2/core.hpp"

namespace locus::core {

// Stage 1 of the Image Queue Manager (paper section 4.2): defects at known
// image locations.
//  * The exit window's optical coating shifts the range of each pixel by a
//    fixed amount: a per-pixel correction table, measured once per scanner.
//  * The exit aperture makes the bottom corners read artificially low: a
//    mask of those corners.

// The per-pixel range offsets of the exit-window coating: metres the coating
// ADDS to the true range of pixel (r, c); the stage subtracts them. Empty
// means identity (no correction).
struct RangeCorrectionTable {
  cv::Mat1f offset_m;
  bool identity() const { return offset_m.empty(); }
};

// Calibration file format (version 1), little-endian:
//   line 1:  "LOCUS-RANGE-CORRECTION 1"
//   line 2:  "rows <R> cols <C>"       (decimal, 2..4096 each)
//   then exactly R * C IEEE-754 float32 values, row-major (pixel (r, c) at
//   index r * C + c), each the offset in metres (finite, |offset| <= 10 m).
// Lines end with '\n'. Nothing may follow the values.
inline constexpr char kRangeCorrectionMagic[] = "LOCUS-RANGE-CORRECTION 1";

// Loads a table. An empty path or a file that does not exist gives the
// identity table (a scanner without a calibration). A file that exists but
// cannot be read or parsed gives INVALID_ARGUMENT (or the I/O error's code)
// with a message naming the file and the offending field.
absl::StatusOr<RangeCorrectionTable> LoadRangeCorrectionTable(const std::string& path);

// Writes `offset_m` (rows x cols, finite) in the format above. INVALID_ARGUMENT
// for an empty or non-finite table; INTERNAL naming the file on I/O failure.
absl::Status WriteRangeCorrectionTable(const std::string& path, const cv::Mat1f& offset_m);

struct KnownRegionDefectOptions {
  // Identity unless loaded (LoadRangeCorrectionTable) by the server.
  RangeCorrectionTable coating_correction;
  // Quarter discs of this radius (pixels), centred on the two bottom image
  // corners, are invalid; 0 disables the corner mask.
  double bottom_corner_radius_px = 24.0;
};

// True when the centre of pixel (row, col) lies within `radius_px` of the
// outer bottom-left or bottom-right corner of a rows x cols image (the
// corner points (rows, 0) and (rows, cols) in pixel-edge coordinates).
// Shared by the stage and the simulator.
bool InBottomCorner(int row, int col, int rows, int cols, double radius_px);

// Subtracts the coating table from every valid range (FAILED_PRECONDITION
// naming coating_correction when its size differs from the image), then
// invalidates the bottom-corner pixels. Returns the number of pixels the
// stage invalidated (the correction invalidates none).
absl::StatusOr<int> CorrectKnownRegionDefects(const KnownRegionDefectOptions& options,
                                              cv::Mat1f* range_m, cv::Mat1b* invalid_reason);

}  // namespace locus::core

#endif  // LOCUS_CORE_PREPROCESSING_KNOWN_REGION_DEFECTS_H_
