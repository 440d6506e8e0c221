#ifndef LOCUS_TESTS_SUPPORT_TERRAIN_TRUTH_H_
#define LOCUS_TESTS_SUPPORT_TERRAIN_TRUTH_H_

// Scoring an elevation map against a terrain whose truth is known.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

#include "core/elevation_map.h"

namespace locus::testing {

// How the KNOWN cells of a map compare with the truth.
struct KnownCellScore {
  int64_t scored = 0;          // KNOWN cells away from discontinuities
  int64_t excluded = 0;        // KNOWN cells within one cell of a discontinuity
  double rms_m = 0.0;          // over the scored cells
  double rms_all_m = 0.0;      // over every KNOWN cell
  double max_abs_all_m = 0.0;  // the largest |error| of any KNOWN cell
};

// Cells next to a jump of more than `jump_m` between neighbouring cell
// centres (8-neighbourhood), dilated by one cell.
inline std::vector<uint8_t> NearDiscontinuity(const core::GridGeometry& grid,
                                              const std::vector<double>& truth, double jump_m) {
  const auto for_neighbours = [&grid](int r, int c, const std::function<void(std::size_t)>& f) {
    for (int dr = -1; dr <= 1; ++dr) {
      for (int dc = -1; dc <= 1; ++dc) {
        const int rr = r + dr, cc = c + dc;
        if (rr >= 0 && cc >= 0 && rr < grid.rows && cc < grid.cols) f(grid.Index(rr, cc));
      }
    }
  };
  std::vector<uint8_t> jump(grid.size(), 0);
  for (int r = 0; r < grid.rows; ++r) {
    for (int c = 0; c < grid.cols; ++c) {
      const std::size_t i = grid.Index(r, c);
      for_neighbours(r, c, [&](std::size_t j) {
        if (std::abs(truth[i] - truth[j]) > jump_m) jump[i] = 1;
      });
    }
  }
  std::vector<uint8_t> near = jump;
  for (int r = 0; r < grid.rows; ++r) {
    for (int c = 0; c < grid.cols; ++c) {
      if (jump[grid.Index(r, c)]) for_neighbours(r, c, [&](std::size_t j) { near[j] = 1; });
    }
  }
  return near;
}

// Scores a map whose frame has the world's z axis (WORLD, or a yawed and
// shifted frame) against the world heights `height_at(x, y)`; cells within
// one cell of a jump above `jump_m` are excluded and counted.
inline KnownCellScore ScoreKnownCells(const core::ElevationMap& map,
                                      const std::function<double(double, double)>& height_at,
                                      double jump_m) {
  const core::GridGeometry& grid = map.grid;
  std::vector<double> truth(grid.size());
  for (int r = 0; r < grid.rows; ++r) {
    for (int c = 0; c < grid.cols; ++c) {
      const Eigen::Vector3d p = map.map_in_world * Eigen::Vector3d(grid.CellCenter(r, c).x(),
                                                                   grid.CellCenter(r, c).y(), 0.0);
      truth[grid.Index(r, c)] = height_at(p.x(), p.y()) - map.map_in_world.translation().z();
    }
  }
  const std::vector<uint8_t> excluded = NearDiscontinuity(grid, truth, jump_m);
  KnownCellScore score;
  double sum_sq = 0.0, sum_sq_all = 0.0;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    if (map.LabelAt(i) != core::CellLabel::kKnown) continue;
    const double error = map.elevation_m[i] - truth[i];
    sum_sq_all += error * error;
    score.max_abs_all_m = std::max(score.max_abs_all_m, std::abs(error));
    if (excluded[i]) {
      ++score.excluded;
      continue;
    }
    sum_sq += error * error;
    ++score.scored;
  }
  score.rms_m = std::sqrt(sum_sq / std::max<int64_t>(score.scored, 1));
  score.rms_all_m = std::sqrt(sum_sq_all / std::max<int64_t>(score.scored + score.excluded, 1));
  return score;
}

}  // namespace locus::testing

#endif  // LOCUS_TESTS_SUPPORT_TERRAIN_TRUTH_H_
