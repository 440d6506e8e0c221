#ifndef LOCUS_TESTS_CLIENT_PIXEL_CHECKS_H_
#define LOCUS_TESTS_CLIENT_PIXEL_CHECKS_H_

// Pixel reading for the picture tests: what a rendered PNG holds, compared
// with the colour map the renderer draws from.

#include "opencv2/core.hpp"
#include "opencv2/imgproc.hpp"

namespace locus::client::testing {

// OpenCV's TURBO colour at `index` (0..255), BGR as the renderer writes it.
inline cv::Vec3b Turbo(int index) {
  cv::Mat one(1, 1, CV_8UC1, cv::Scalar(index));
  cv::Mat colour;
  cv::applyColorMap(one, colour, cv::COLORMAP_TURBO);
  return colour.at<cv::Vec3b>(0, 0);
}

inline cv::Vec3b At(const cv::Mat& image, cv::Point p) { return image.at<cv::Vec3b>(p); }

}  // namespace locus::client::testing

#endif  // LOCUS_TESTS_CLIENT_PIXEL_CHECKS_H_
