#include "core/range_pyramid.h"

#include <algorithm>
#include <bit>
#include <limits>

#include "core/plane_pool.h"

namespace locus::core {
namespace {

constexpr float kNotInterpolable = -std::numeric_limits<float>::infinity();

}  // namespace

RangePyramid::RangePyramid(const cv::Mat1f& range_m, const cv::Mat1b& quad_ok,
                           cv::MatAllocator* allocator) {
  // Row pointers and branch-free minima: the loops vectorise, and a frame
  // decoded on a cache miss builds its pyramid anew.
  cv::Mat1f base = AllocateMat<float>(quad_ok.rows, quad_ok.cols, allocator);
  for (int r = 0; r < quad_ok.rows; ++r) {
    const float* upper = range_m[r];
    const float* lower = range_m[r + 1];
    const uint8_t* ok = quad_ok[r];
    float* out = base[r];
    for (int c = 0; c < quad_ok.cols; ++c) {
      const float m = std::min(std::min(upper[c], upper[c + 1]), std::min(lower[c], lower[c + 1]));
      out[c] = ok[c] ? m : kNotInterpolable;
    }
  }
  levels_.push_back(base);
  while (levels_.back().rows > 1 || levels_.back().cols > 1) {
    const cv::Mat1f& fine = levels_.back();
    cv::Mat1f coarse = AllocateMat<float>((fine.rows + 1) / 2, (fine.cols + 1) / 2, allocator);
    const int full_cols = fine.cols / 2;  // coarse columns over two fine ones
    for (int r = 0; r < coarse.rows; ++r) {
      const float* upper = fine[2 * r];
      const float* lower = fine[std::min(2 * r + 1, fine.rows - 1)];
      float* out = coarse[r];
      for (int c = 0; c < full_cols; ++c) {
        out[c] = std::min(std::min(upper[2 * c], upper[2 * c + 1]),
                          std::min(lower[2 * c], lower[2 * c + 1]));
      }
      if (full_cols < coarse.cols) {
        out[full_cols] = std::min(upper[2 * full_cols], lower[2 * full_cols]);
      }
    }
    levels_.push_back(coarse);
  }
}

float RangePyramid::MinInterpolableRange(int row0, int col0, int row1, int col1) const {
  if (levels_.empty()) return kNotInterpolable;
  const BlockSpan span = BlocksCovering(row0, col0, row1, col1);
  float m = std::numeric_limits<float>::infinity();
  for (int r = span.row0; r <= span.row1; ++r) {
    const float* block_row = (*span.blocks)[r];
    for (int c = span.col0; c <= span.col1; ++c) m = std::min(m, block_row[c]);
  }
  return m;
}

bool RangePyramid::InterpolableBeyond(double range_m, int row0, int col0, int row1,
                                      int col1) const {
  if (levels_.empty()) return false;
  const BlockSpan span = BlocksCovering(row0, col0, row1, col1);
  for (int r = span.row0; r <= span.row1; ++r) {
    const float* block_row = (*span.blocks)[r];
    for (int c = span.col0; c <= span.col1; ++c) {
      if (!(range_m < block_row[c])) return false;
    }
  }
  return true;
}

RangePyramid::BlockSpan RangePyramid::BlocksCovering(int row0, int col0, int row1, int col1) const {
  const cv::Mat1f& base = levels_.front();
  row0 = std::clamp(row0, 0, base.rows - 1);
  row1 = std::clamp(row1, 0, base.rows - 1);
  col0 = std::clamp(col0, 0, base.cols - 1);
  col1 = std::clamp(col1, 0, base.cols - 1);
  const unsigned extent = static_cast<unsigned>(std::max(row1 - row0, col1 - col0) + 1);
  // Blocks of at least a quarter of the extent: at most 5 x 5 of them cover
  // the region, which they overshoot by less than a quarter of it (larger
  // blocks overshoot by up to the extent, and a stretch of line just above
  // the surface then meets the nearer ground below it).
  const int level =
      std::clamp<int>(std::bit_width(extent - 1) - 2, 0, static_cast<int>(levels_.size()) - 1);
  return {&levels_[level], row0 >> level, col0 >> level, row1 >> level, col1 >> level};
}

}  // namespace locus::core
