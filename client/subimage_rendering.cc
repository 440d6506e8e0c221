#include "client/subimage_rendering.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "client/file_output.h"
#include "client/internal/map_annotation.h"
#include "opencv2/imgproc.hpp"

namespace locus::client {
namespace {

using internal::ToScalar;

constexpr int kMarginPx = 10;
constexpr int kPanelTargetPx = 384;  // a 256-pixel image is drawn at 2x, a 1024 one at 1x
constexpr int kCaptionPx = 2 * internal::kTextLinePx;
constexpr uint8_t kNearGrey = 230;
constexpr uint8_t kFarGrey = 90;

void RangeExtremes(const core::Subimage& subimage, SubimagePanel& panel) {
  float lo = std::numeric_limits<float>::infinity();
  float hi = -std::numeric_limits<float>::infinity();
  for (int r = 0; r < subimage.range_m.rows; ++r) {
    for (int c = 0; c < subimage.range_m.cols; ++c) {
      const float range = subimage.range_m(r, c);
      if (std::isfinite(range)) {
        lo = std::min(lo, range);
        hi = std::max(hi, range);
      }
    }
  }
  panel.min_range_m = lo <= hi ? lo : 0.0f;
  panel.max_range_m = lo <= hi ? hi : 0.0f;
}

cv::Vec3b PixelColour(const core::Subimage& subimage, const SubimagePanel& panel, int r, int c) {
  if (subimage.edges(r, c) != 0) return kRangeEdgeBgr;
  const float range = subimage.range_m(r, c);
  if (!std::isfinite(range)) return kInvalidRangeBgr;
  const double span = panel.max_range_m - panel.min_range_m;
  const double t = span > 0.0 ? (range - panel.min_range_m) / span : 0.5;
  const auto grey = static_cast<uint8_t>(std::lround(kNearGrey + t * (kFarGrey - kNearGrey)));
  return cv::Vec3b(grey, grey, grey);
}

void DrawPanel(const core::Subimage& subimage, SubimagePanel& panel, cv::Mat& image) {
  image(panel.image_area).setTo(ToScalar(kOutsideSubimageBgr));
  RangeExtremes(subimage, panel);
  const core::PixelRect& rect = subimage.rect;
  for (int r = 0; r < rect.rows; ++r) {
    for (int c = 0; c < rect.cols; ++c) {
      const cv::Rect block(panel.rectangle.x + c * panel.scale, panel.rectangle.y + r * panel.scale,
                           panel.scale, panel.scale);
      image(block).setTo(ToScalar(PixelColour(subimage, panel, r, c)));
    }
  }
  const cv::Rect& box = panel.rectangle;
  cv::rectangle(image, cv::Rect(box.x - 1, box.y - 1, box.width + 2, box.height + 2),
                ToScalar(kSubimageFrameBgr), 1);
  const int below = panel.image_area.br().y;
  internal::PutText(image, absl::StrCat(subimage.source_id, " frame ", subimage.frame_id),
                    cv::Point(panel.image_area.x, below + 14));
  internal::PutText(
      image,
      absl::StrFormat("rows %d+%d, cols %d+%d; range %.2f-%.2f m", rect.row_offset, rect.rows,
                      rect.col_offset, rect.cols, panel.min_range_m, panel.max_range_m),
      cv::Point(panel.image_area.x, below + 14 + internal::kTextLinePx));
}

}  // namespace

absl::StatusOr<RenderedSubimages> RenderSubimages(const std::vector<core::Subimage>& subimages,
                                                  int max_panels) {
  if (subimages.empty()) return absl::InvalidArgumentError("subimages: none to draw");
  if (max_panels < 1) {
    return absl::InvalidArgumentError(absl::StrCat("max_panels: must be >= 1, got ", max_panels));
  }
  const std::size_t count = std::min<std::size_t>(subimages.size(), max_panels);
  RenderedSubimages out;
  int width = kMarginPx;
  int height = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const core::Subimage& s = subimages[i];
    SubimagePanel panel;
    panel.source_id = s.source_id;
    panel.frame_id = s.frame_id;
    panel.scale = std::max(1, kPanelTargetPx / std::max(s.scanner.rows, s.scanner.cols));
    panel.image_area =
        cv::Rect(width, kMarginPx, s.scanner.cols * panel.scale, s.scanner.rows * panel.scale);
    panel.rectangle = cv::Rect(width + s.rect.col_offset * panel.scale,
                               kMarginPx + s.rect.row_offset * panel.scale,
                               s.rect.cols * panel.scale, s.rect.rows * panel.scale);
    width += std::max(panel.image_area.width, 300) + kMarginPx;
    height = std::max(height, panel.image_area.height);
    out.panels.push_back(panel);
  }
  out.image = cv::Mat(kMarginPx + height + kCaptionPx + kMarginPx, width, CV_8UC3,
                      cv::Scalar(255, 255, 255));
  for (std::size_t i = 0; i < count; ++i) DrawPanel(subimages[i], out.panels[i], out.image);
  return out;
}

absl::Status WriteSubimagesPng(const std::vector<core::Subimage>& subimages, int max_panels,
                               const std::string& path) {
  absl::StatusOr<RenderedSubimages> rendered = RenderSubimages(subimages, max_panels);
  if (!rendered.ok()) return rendered.status();
  return WritePngFile(rendered->image, path);
}

}  // namespace locus::client
