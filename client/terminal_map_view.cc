#include "client/terminal_map_view.h"

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace locus::client {
namespace {

constexpr char kUpperHalfBlock[] = "\u2580";
constexpr char kReset[] = "\x1b[0m";

std::string Colour(int layer, const cv::Vec3b& bgr) {
  return absl::StrFormat("\x1b[%d;2;%d;%d;%dm", layer, bgr[2], bgr[1], bgr[0]);
}

}  // namespace

absl::StatusOr<std::string> TerminalMapView(const core::ElevationMap& map,
                                            const RenderOptions& options, int max_columns) {
  if (max_columns < 1) {
    return absl::InvalidArgumentError(absl::StrCat("max_columns: must be >= 1, got ", max_columns));
  }
  absl::StatusOr<cv::Mat> cells = RenderCellColours(map, options);
  if (!cells.ok()) return cells.status();
  // Cells per character column; a character is two cells tall.
  const int step = (cells->cols + max_columns - 1) / max_columns;
  const int columns = (cells->cols + step - 1) / step;
  const int rows = (cells->rows + step - 1) / step;
  auto sample = [&](int row, int col) {
    return cells->at<cv::Vec3b>(std::min(row * step, cells->rows - 1),
                                std::min(col * step, cells->cols - 1));
  };
  std::string view;
  for (int row = 0; row < rows; row += 2) {
    for (int col = 0; col < columns; ++col) {
      absl::StrAppend(&view, Colour(38, sample(row, col)));
      // An odd last row has no lower half: the terminal's own background.
      if (row + 1 < rows) {
        absl::StrAppend(&view, Colour(48, sample(row + 1, col)));
      } else {
        absl::StrAppend(&view, "\x1b[49m");
      }
      absl::StrAppend(&view, kUpperHalfBlock);
    }
    absl::StrAppend(&view, kReset, "\n");
  }
  return view;
}

}  // namespace locus::client
