#include "client/terminal_map_view.h"

#include <string>
#include <vector>

#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/client/synthetic_map.h"
#include "tests/support/status_matchers.h"

namespace locus::client {
namespace {

using ::locus::client::testing::kCols;
using ::locus::client::testing::kRows;
using ::locus::client::testing::SyntheticMap;
using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;

// The foreground and background colours of each character of a line.
struct Character {
  cv::Vec3b upper;
  cv::Vec3b lower;
};

std::vector<Character> Characters(const std::string& line) {
  std::vector<Character> out;
  std::size_t at = 0;
  int r = 0, g = 0, b = 0, r2 = 0, g2 = 0, b2 = 0, used = 0;
  while (std::sscanf(line.c_str() + at, "\x1b[38;2;%d;%d;%dm\x1b[48;2;%d;%d;%dm\u2580%n", &r, &g,
                     &b, &r2, &g2, &b2, &used) == 6) {
    out.push_back({cv::Vec3b(b, g, r), cv::Vec3b(b2, g2, r2)});
    at += used;
  }
  return out;
}

TEST(TerminalMapView, EachCharacterShowsTwoCellsInThePicturesColours) {
  const core::ElevationMap map = SyntheticMap();  // 6 rows x 8 cols
  auto view = TerminalMapView(map, {}, 100);
  ASSERT_THAT(view, IsOk());
  auto cells = RenderCellColours(map, {});
  ASSERT_THAT(cells, IsOk());
  const std::vector<std::string> lines = absl::StrSplit(*view, '\n', absl::SkipEmpty());
  ASSERT_EQ(lines.size(), static_cast<std::size_t>(kRows / 2));
  for (std::size_t line = 0; line < lines.size(); ++line) {
    EXPECT_TRUE(absl::EndsWith(lines[line], "\x1b[0m"));
    const std::vector<Character> row = Characters(lines[line]);
    ASSERT_EQ(row.size(), static_cast<std::size_t>(kCols)) << line;
    for (int col = 0; col < kCols; ++col) {
      // Text line 0 holds the map's two last rows (+y up).
      EXPECT_EQ(row[col].upper, cells->at<cv::Vec3b>(2 * line, col)) << line << "," << col;
      EXPECT_EQ(row[col].lower, cells->at<cv::Vec3b>(2 * line + 1, col)) << line << "," << col;
    }
  }
  // The UNKNOWN row (map row 2) is black: picture row 3, the lower half of line 1.
  EXPECT_EQ(Characters(lines[1])[3].lower, kUnknownBgr);
}

TEST(TerminalMapView, WideMapsAreSampledDownKeepingTheirAspect) {
  core::GridGeometry grid;
  grid.resolution_m = 0.1;
  grid.rows = 40;
  grid.cols = 400;
  const core::ElevationMap map = core::ElevationMap::AllUnknown(grid, core::Pose3::Identity());
  auto view = TerminalMapView(map, {}, 100);
  ASSERT_THAT(view, IsOk());
  const std::vector<std::string> lines = absl::StrSplit(*view, '\n', absl::SkipEmpty());
  // 4 cells per character: 100 columns, 10 sampled rows, 5 lines.
  ASSERT_EQ(lines.size(), 5u);
  EXPECT_EQ(Characters(lines[0]).size(), 100u);
  EXPECT_THAT(TerminalMapView(map, {}, 0), StatusIs(absl::StatusCode::kInvalidArgument));
}

}  // namespace
}  // namespace locus::client
