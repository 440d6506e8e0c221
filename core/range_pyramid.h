#ifndef LOCUS_CORE_RANGE_PYRAMID_H_
#define LOCUS_CORE_RANGE_PYRAMID_H_

#include <vector>

#include "opencv2/core.hpp"

namespace locus::core {

// Block minima of the interpolable ranges of an image, over power-of-two
// blocks of quads, so the Locus search can prove a whole stretch of a cell's
// line to be free space with a few look-ups instead of one sample a pixel.
class RangePyramid {
 public:
  RangePyramid() = default;
  // `range_m`: rows x cols metres; `quad_ok`: (rows-1) x (cols-1), 1 where the
  // quad (r, c)..(r+1, c+1) may be interpolated. The levels' buffers come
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

 private:
  // The blocks of one level that cover quads [row0, row1] x [col0, col1]
  // (clamped to the image), inclusive.
  struct BlockSpan {
    const cv::Mat1f* blocks;
    int row0, col0, row1, col1;
  };
  BlockSpan BlocksCovering(int row0, int col0, int row1, int col1) const;

  // levels_[k](r, c): minimum over quads [r * 2^k, (r+1) * 2^k) x [...];
  // -infinity when any is not interpolable.
  std::vector<cv::Mat1f> levels_;
};

}  // namespace locus::core

#endif  // LOCUS_CORE_RANGE_PYRAMID_H_
