#ifndef LOCUS_SENSOR_BRIDGE_BRIDGE_PNG_DATASET_H_
#define LOCUS_SENSOR_BRIDGE_BRIDGE_PNG_DATASET_H_

// A range data set as such sets are commonly shipped: a directory of 16-bit
// PNG range and reflectance images and a pose file, frames.csv, with one
// line per frame (time, body pose, calibration, range conversion, scanner
// geometry, temperature, legs). The layout and an example are in
// sensor_bridge/README.md ("PNG directory import"). --source png --dir DIR
// reads it (png_frame_source.h); PngDatasetWriter writes one (the tests
// make theirs from the simulator).

#include <cstdint>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/range_frame.h"
#include "locus/v1/frame.pb.h"

namespace locus::bridge {

inline constexpr char kPngDatasetPoseFile[] = "frames.csv";

// The columns of frames.csv before the legs, in order; then four per leg i
// (leg<i>_x_m, leg<i>_y_m, leg<i>_z_m, leg<i>_contact), any number of legs.
const std::vector<std::string>& PngDatasetColumns();

// The header line for `legs` legs (no line end).
std::string PngDatasetHeader(int legs);

// One line of frames.csv with the images it names read from `dir`: the
// frame as sent, its poses exactly as written (sensor_in_world composed
// from them). `legs` is the header's count; `where` ("DIR/frames.csv:LINE")
// prefixes every error: INVALID_ARGUMENT naming the column for a field that
// does not parse, NOT_FOUND naming an image that cannot be read,
// INVALID_ARGUMENT for an image that is not 16-bit single-channel, whose
// size differs from its pair's, or with a sample above 4095 (12 bits).
absl::StatusOr<v1::Frame> ParsePngDatasetLine(const std::string& line, int legs,
                                              const std::string& dir, const std::string& where);

// Writes a data set: the PNGs range/<frame_id>.png and
// reflectance/<frame_id>.png and a line of frames.csv per frame. Not
// thread-safe.
class PngDatasetWriter {
 public:
  // Creates `dir` (and its images' folders) and frames.csv with the header
  // for `legs` legs; UNAVAILABLE naming the file when it cannot.
  static absl::StatusOr<std::unique_ptr<PngDatasetWriter>> Create(const std::string& dir, int legs);

  // INVALID_ARGUMENT when the frame has another number of legs;
  // UNAVAILABLE when a file cannot be written. Numbers are written with 17
  // significant digits, so they read back bit for bit.
  absl::Status Append(const core::RangeFrame& frame);

 private:
  PngDatasetWriter(std::string dir, int legs, std::ofstream csv);
  std::string dir_;
  int legs_;
  std::ofstream csv_;
};

}  // namespace locus::bridge

#endif  // LOCUS_SENSOR_BRIDGE_BRIDGE_PNG_DATASET_H_
