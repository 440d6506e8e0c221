#ifndef LOCUS_CORE_RANGE_PYRAMID_H_
#define LOCUS_CORE_RANGE_PYRAMID_H_

#include <algorithm>
#include <cstddef>
#include <limits>
#include <vector>

#include "opencv2/core.hpp"

namespace locus::core {

// Block minima of the interpolable ranges of an image, over power-of-two
// blocks of quads, so the Locus search can prove a whole stretch of a cell's
// line to be free space with a few look-ups instead of one sample a pixel.
// Single quads are answered from the image itself (it shares the planes,
// as cv::Mat does), so the pyramid adds a third of a float a quad, not
// four thirds: decoded frames are cached by their bytes.
class RangePyramid {
 public:
  RangePyramid() = default;
  // `range_m`: rows x cols metres; `quad_ok`: (rows-1) x (cols-1), 1 where the
  // quad (r, c)..(r+1, c+1) may be interpolated. Both are shared, not copied,
  // and must not change while the pyramid is used. The levels' buffers come
  // from `allocator` (OpenCV's default when null).
  RangePyramid(const cv::Mat1f& range_m, const cv::Mat1b& quad_ok,
               cv::MatAllocator* allocator = nullptr);

  // The smallest range any bilinear sample inside quads [row0, row1] x
  // [col0, col1] (inclusive, clamped to the image) can take; -infinity when
  // one of those quads may not be interpolated. Conservative: may look at a
  // slightly larger region.
  float MinInterpolableRange(int row0, int col0, int row1, int col1) const;

  // MinInterpolableRange(row0, col0, row1, col1) > range_m, stopping at the
  // first block that is not (the solver asks this of every stretch of a
  // line it tries to skip, and most near the surface fail early).
  bool InterpolableBeyond(double range_m, int row0, int col0, int row1, int col1) const;

  // The bytes of the levels of a pyramid over quad_rows x quad_cols quads
  // (the image's planes not included).
  static std::size_t LevelBytesFor(int quad_rows, int quad_cols);

 private:
  // The blocks of one level that cover quads [row0, row1] x [col0, col1]
  // (clamped to the image), inclusive; level 0 is the quads themselves.
  struct BlockSpan {
    int level;
    int row0, col0, row1, col1;
  };
  BlockSpan BlocksCovering(int row0, int col0, int row1, int col1) const;
  // The smallest range of quad (r, c)'s corners; -infinity when it may not
  // be interpolated.
  float QuadMinimum(int r, int c) const {
    if (!quad_ok_(r, c)) return -std::numeric_limits<float>::infinity();
    const float* upper = range_m_[r] + c;
    const float* lower = range_m_[r + 1] + c;
    return std::min(std::min(upper[0], upper[1]), std::min(lower[0], lower[1]));
  }

  cv::Mat1f range_m_;
  cv::Mat1b quad_ok_;
  // levels_[k - 1](r, c): minimum over quads [r * 2^k, (r+1) * 2^k) x
  // [...], k >= 1; -infinity when any is not interpolable.
  std::vector<cv::Mat1f> levels_;
};

}  // namespace locus::core

#endif  // LOCUS_CORE_RANGE_PYRAMID_H_
