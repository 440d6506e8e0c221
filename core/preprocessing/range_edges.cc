#include "core/preprocessing/range_edges.h"

#include <algorithm>
#include <cmath>

#include "opencv2/imgproc.hpp"

namespace locus::core {
namespace {

// Metres per pixel of gradient per 16-bit count handed to cv::Canny.
constexpr double kCountsPerMetrePerPixel = 1000.0;

// A step peaks at least this share of the gradient beside it above it; a
// surface curving at grazing incidence (its gradient grows with range)
// makes smaller bumps.
constexpr double kPeakRatio = 0.25;

// Bilinear sample of `m` at (row, col), clamped to the image.
double SampleAt(const cv::Mat1f& m, double row, double col) {
  row = std::clamp(row, 0.0, m.rows - 1.0);
  col = std::clamp(col, 0.0, m.cols - 1.0);
  const int r = std::min(static_cast<int>(row), m.rows - 2);
  const int c = std::min(static_cast<int>(col), m.cols - 2);
  const double v = row - r, u = col - c;
  return (1 - v) * ((1 - u) * m(r, c) + u * m(r, c + 1)) +
         v * ((1 - u) * m(r + 1, c) + u * m(r + 1, c + 1));
}

// Whether the range gradient at (r, c), along its own direction n, stands
// above the gradient offset_px either side by more than `margin` (metres
// per pixel): a step in range is a peak of its gradient across the edge; a
// break of slope (a crease, a riser's foot) only moves the gradient from
// one value to another, and the peak test leaves it out.
bool GradientPeaksAcross(const cv::Mat1f& gx, const cv::Mat1f& gy, int r, int c, double offset_px,
                         double margin) {
  const double x = gx(r, c), y = gy(r, c);
  const double magnitude = std::hypot(x, y);
  if (!(magnitude > 0.0)) return false;
  const double nx = x / magnitude, ny = y / magnitude;
  const auto along = [&](double t) {
    const double row = r + t * ny, col = c + t * nx;
    return SampleAt(gx, row, col) * nx + SampleAt(gy, row, col) * ny;
  };
  const double beside = std::max(along(-offset_px), along(offset_px));
  return magnitude - beside > std::max(margin, kPeakRatio * beside);
}

}  // namespace

cv::Mat1b DetectRangeEdges(const RangeEdgeOptions& options, const cv::Mat1f& range_m,
                           double range_stddev_m) {
  const int rows = range_m.rows, cols = range_m.cols;
  // The filled ranges and their weights side by side in one two-channel
  // image: one Gaussian pass over both instead of two.
  cv::Mat1f weight(rows, cols);
  cv::Mat2f filled_and_weight(rows, cols);
  for (int r = 0; r < rows; ++r) {
    const float* in = range_m[r];
    float* w = weight[r];
    cv::Vec2f* fw = filled_and_weight[r];
    for (int c = 0; c < cols; ++c) {
      const bool valid = !std::isnan(in[c]);
      w[c] = valid ? 1.0f : 0.0f;
      fw[c] = cv::Vec2f(valid ? in[c] : 0.0f, w[c]);
    }
  }
  const double sigma = options.smoothing_sigma_px;
  const int ksize = 2 * static_cast<int>(std::ceil(3.0 * sigma)) + 1;
  cv::Mat2f smooth_and_weight;
  cv::GaussianBlur(filled_and_weight, smooth_and_weight, cv::Size(ksize, ksize), sigma, sigma,
                   cv::BORDER_REPLICATE);
  cv::Mat1f smooth(rows, cols);
  for (int r = 0; r < rows; ++r) {
    const cv::Vec2f* sw = smooth_and_weight[r];
    float* s = smooth[r];
    for (int c = 0; c < cols; ++c) {
      // Invalid pixels take the local mean of their valid neighbours (or 0).
      // Divides by 1 where the weight is too small so the loop has no
      // branch; the result is the same.
      const bool weighted = sw[c][1] > 1e-3f;
      const float mean = sw[c][0] / (weighted ? sw[c][1] : 1.0f);
      s[c] = weighted ? mean : 0.0f;
    }
  }
  cv::Mat1f gx, gy;
  cv::Sobel(smooth, gx, CV_32F, 1, 0, 3, 1.0 / 8.0, 0.0, cv::BORDER_REPLICATE);
  cv::Sobel(smooth, gy, CV_32F, 0, 1, 3, 1.0 / 8.0, 0.0, cv::BORDER_REPLICATE);
  cv::Mat1f magnitude;
  cv::magnitude(gx, gy, magnitude);
  cv::Mat1f trend;
  const int window = std::max(3, options.trend_window_px | 1);
  cv::morphologyEx(magnitude, trend, cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_RECT, cv::Size(window, window)),
                   cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);

  cv::Mat dx(rows, cols, CV_16SC1), dy(rows, cols, CV_16SC1);
  for (int r = 0; r < rows; ++r) {
    const float* m = magnitude[r];
    const float* t = trend[r];
    const float* x = gx[r];
    const float* y = gy[r];
    const float* w = weight[r];
    int16_t* ox = dx.ptr<int16_t>(r);
    int16_t* oy = dy.ptr<int16_t>(r);
    for (int c = 0; c < cols; ++c) {
      const float residual = m[c] - t[c];
      // Branch-free (it vectorises): every pixel is scaled, dividing by 1
      // where the magnitude may be 0, and only kept pixels take the result.
      const bool keep = residual > 0.0f && w[c] != 0.0f;
      const double scale = kCountsPerMetrePerPixel * residual / (keep ? m[c] : 1.0f);
      ox[c] = keep ? static_cast<int16_t>(std::clamp(x[c] * scale, -32767.0, 32767.0)) : 0;
      oy[c] = keep ? static_cast<int16_t>(std::clamp(y[c] * scale, -32767.0, 32767.0)) : 0;
    }
  }
  // Gradient noise (per component) of white range noise after the Gaussian
  // and the Sobel: sigma_n / (sqrt(8 pi) sigma^2) for a continuous Gaussian
  // derivative; the Sobel's own smoothing makes it a bit smaller.
  const double noise = range_stddev_m / (std::sqrt(8.0 * M_PI) * sigma * sigma);
  // The peak gradient of a smoothed step of height h is h / (sqrt(2 pi) sigma).
  const double step = options.min_jump_m / (std::sqrt(2.0 * M_PI) * sigma);
  const double low = std::max(options.low_threshold_sigmas * noise, 0.5 * step);
  const double high = std::max(options.high_threshold_sigmas * noise, step);
  cv::Mat edges;
  cv::Canny(dx, dy, edges, low * kCountsPerMetrePerPixel, high * kCountsPerMetrePerPixel, true);
  cv::Mat1b out = edges;
  const double peak_offset_px = options.peak_offset_px;
  for (int r = 0; r < rows; ++r) {
    const float* w = weight[r];
    uint8_t* e = out[r];
    for (int c = 0; c < cols; ++c) {
      e[c] = w[c] == 0.0f ? 0 : e[c];
      if (e[c] != 0 && !GradientPeaksAcross(gx, gy, r, c, peak_offset_px, low)) e[c] = 0;
    }
  }
  return out;
}

}  // namespace locus::core
