#include "core/range_pyramid.h"

#include <algorithm>
#include <bit>
#include <cstddef>
#include <limits>

#include "core/plane_pool.h"

namespace locus::core {
namespace {

constexpr float kNotInterpolable = -std::numeric_limits<float>::infinity();

}  // namespace

RangePyramid::RangePyramid(const cv::Mat1f& range_m, const cv::Mat1b& quad_ok,
                           cv::MatAllocator* allocator)
    : range_m_(range_m), quad_ok_(quad_ok) {
  if (quad_ok.empty()) return;
  // Row pointers and branch-free minima, so that the loops vectorise: a
  // frame decoded on a cache miss builds its pyramid anew. Level 1 from
  // the image: 2 x 2 quads span 3 x 3 pixels.
  cv::Mat1f first = AllocateMat<float>((quad_ok.rows + 1) / 2, (quad_ok.cols + 1) / 2, allocator);
  for (int r = 0; r < first.rows; ++r) {
    const int quad_rows = std::min(2, quad_ok.rows - 2 * r);
    float* out = first[r];
    for (int c = 0; c < first.cols; ++c) {
      const int quad_cols = std::min(2, quad_ok.cols - 2 * c);
      bool ok = true;
      float m = std::numeric_limits<float>::infinity();
      for (int pr = 2 * r; pr <= 2 * r + quad_rows; ++pr) {
        const float* row = range_m[pr] + 2 * static_cast<std::ptrdiff_t>(c);
        for (int pc = 0; pc <= quad_cols; ++pc) m = std::min(m, row[pc]);
      }
      for (int qr = 2 * r; qr < 2 * r + quad_rows; ++qr) {
        for (int qc = 2 * c; qc < 2 * c + quad_cols; ++qc) ok = ok && quad_ok(qr, qc) != 0;
      }
      out[c] = ok ? m : kNotInterpolable;
    }
  }
  levels_.push_back(first);
  while (levels_.back().rows > 1 || levels_.back().cols > 1) {
    const cv::Mat1f& fine = levels_.back();
    cv::Mat1f coarse = AllocateMat<float>((fine.rows + 1) / 2, (fine.cols + 1) / 2, allocator);
    const std::ptrdiff_t full_cols = fine.cols / 2;  // coarse columns over two fine ones
    for (int r = 0; r < coarse.rows; ++r) {
      const float* upper = fine[2 * r];
      const float* lower = fine[std::min(2 * r + 1, fine.rows - 1)];
      float* out = coarse[r];
      for (std::ptrdiff_t c = 0; c < full_cols; ++c) {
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
  if (quad_ok_.empty()) return kNotInterpolable;
  const BlockSpan span = BlocksCovering(row0, col0, row1, col1);
  float m = std::numeric_limits<float>::infinity();
  for (int r = span.row0; r <= span.row1; ++r) {
    if (span.level == 0) {
      for (int c = span.col0; c <= span.col1; ++c) m = std::min(m, QuadMinimum(r, c));
      continue;
    }
    const float* block_row = levels_[span.level - 1][r];
    for (int c = span.col0; c <= span.col1; ++c) m = std::min(m, block_row[c]);
  }
  return m;
}

bool RangePyramid::InterpolableBeyond(double range_m, int row0, int col0, int row1,
                                      int col1) const {
  if (quad_ok_.empty()) return false;
  const BlockSpan span = BlocksCovering(row0, col0, row1, col1);
  for (int r = span.row0; r <= span.row1; ++r) {
    if (span.level == 0) {
      for (int c = span.col0; c <= span.col1; ++c) {
        if (!(range_m < QuadMinimum(r, c))) return false;
      }
      continue;
    }
    const float* block_row = levels_[span.level - 1][r];
    for (int c = span.col0; c <= span.col1; ++c) {
      if (!(range_m < block_row[c])) return false;
    }
  }
  return true;
}

std::size_t RangePyramid::LevelBytesFor(int quad_rows, int quad_cols) {
  std::size_t bytes = 0;
  if (quad_rows <= 0 || quad_cols <= 0) return bytes;
  do {
    quad_rows = (quad_rows + 1) / 2;
    quad_cols = (quad_cols + 1) / 2;
    bytes += static_cast<std::size_t>(quad_rows) * quad_cols * sizeof(float);
  } while (quad_rows > 1 || quad_cols > 1);
  return bytes;
}

RangePyramid::BlockSpan RangePyramid::BlocksCovering(int row0, int col0, int row1, int col1) const {
  row0 = std::clamp(row0, 0, quad_ok_.rows - 1);
  row1 = std::clamp(row1, 0, quad_ok_.rows - 1);
  col0 = std::clamp(col0, 0, quad_ok_.cols - 1);
  col1 = std::clamp(col1, 0, quad_ok_.cols - 1);
  const unsigned extent = static_cast<unsigned>(std::max(row1 - row0, col1 - col0) + 1);
  // Blocks of at least a quarter of the extent: at most 5 x 5 of them cover
  // the region, which they overshoot by less than a quarter of it (larger
  // blocks overshoot by up to the extent, and a stretch of line just above
  // the surface then meets the nearer ground below it).
  const int level =
      std::clamp<int>(std::bit_width(extent - 1) - 2, 0, static_cast<int>(levels_.size()));
  return {level, row0 >> level, col0 >> level, row1 >> level, col1 >> level};
}

}  // namespace locus::core
