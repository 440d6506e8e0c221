#ifndef LOCUS_SENSOR_BRIDGE_SIM_NPY_GRID_H_
#define LOCUS_SENSOR_BRIDGE_SIM_NPY_GRID_H_

// A 2-D NumPy array file (.npy, as numpy.save writes it) as a grid of
// doubles, for elevation models shipped as arrays.

#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace locus::sim {

struct NpyGrid {
  int rows = 0;
  int cols = 0;
  std::vector<double> values;  // row-major: value (r, c) at r * cols + c
};

// Reads format versions 1.0-3.0 holding a 2-D array of little-endian (or
// single-byte) float32/64 or signed/unsigned 8-64-bit integers, in C or
// Fortran order. NOT_FOUND when the file cannot be opened; INVALID_ARGUMENT
// naming the file for anything else (not .npy, another dtype or rank, a
// header or data cut short).
absl::StatusOr<NpyGrid> ReadNpyGrid(const std::string& path);

}  // namespace locus::sim

#endif  // LOCUS_SENSOR_BRIDGE_SIM_NPY_GRID_H_
