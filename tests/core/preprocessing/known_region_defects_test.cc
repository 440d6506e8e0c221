#include "core/preprocessing/known_region_defects.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "core/preprocessing/pixel_rejection.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/support/status_matchers.h"

namespace locus::core {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;
using ::testing::AllOf;
using ::testing::HasSubstr;

std::string TempPath(const std::string& name) {
  return (std::filesystem::path(::testing::TempDir()) / name).string();
}

void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

TEST(RangeCorrectionFile, RoundTripsAGoodTable) {
  cv::Mat1f offsets(3, 4);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) offsets(r, c) = 0.01f * (r * 4 + c) - 0.05f;
  const std::string path = TempPath("good.lrc");
  ASSERT_THAT(WriteRangeCorrectionTable(path, offsets), IsOk());
  auto table = LoadRangeCorrectionTable(path);
  ASSERT_THAT(table, IsOk());
  ASSERT_FALSE(table->identity());
  EXPECT_EQ(cv::norm(table->offset_m, offsets, cv::NORM_INF), 0.0);
}

TEST(RangeCorrectionFile, MissingFileOrEmptyPathIsIdentity) {
  auto missing = LoadRangeCorrectionTable(TempPath("does_not_exist.lrc"));
  ASSERT_THAT(missing, IsOk());
  EXPECT_TRUE(missing->identity());
  auto empty = LoadRangeCorrectionTable("");
  ASSERT_THAT(empty, IsOk());
  EXPECT_TRUE(empty->identity());
}

TEST(RangeCorrectionFile, CorruptFilesAreErrorsNamingTheFileAndField) {
  const std::string path = TempPath("corrupt.lrc");
  WriteBytes(path, "NOT-A-TABLE\nrows 2 cols 2\n");
  EXPECT_THAT(
      LoadRangeCorrectionTable(path),
      StatusIs(absl::StatusCode::kInvalidArgument, AllOf(HasSubstr(path), HasSubstr("header"))));

  WriteBytes(path, std::string(kRangeCorrectionMagic) + "\nrows two cols 2\n");
  EXPECT_THAT(LoadRangeCorrectionTable(path),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       AllOf(HasSubstr(path), HasSubstr("dimensions"))));

  WriteBytes(path,
             std::string(kRangeCorrectionMagic) + "\nrows 2 cols 2\n" + std::string(12, '\0'));
  EXPECT_THAT(
      LoadRangeCorrectionTable(path),
      StatusIs(absl::StatusCode::kInvalidArgument, AllOf(HasSubstr(path), HasSubstr("offsets"))));

  std::string bytes = std::string(kRangeCorrectionMagic) + "\nrows 2 cols 2\n";
  const float values[4] = {0.0f, std::numeric_limits<float>::quiet_NaN(), 0.0f, 0.0f};
  bytes.append(reinterpret_cast<const char*>(values), sizeof(values));
  WriteBytes(path, bytes);
  EXPECT_THAT(LoadRangeCorrectionTable(path),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       AllOf(HasSubstr(path), HasSubstr("pixel (0, 1)"))));
}

TEST(KnownRegionDefects, SubtractsTheCoatingTable) {
  cv::Mat1f range(4, 4, 5.0f);
  range(1, 1) = std::numeric_limits<float>::quiet_NaN();
  KnownRegionDefectOptions options;
  options.bottom_corner_radius_px = 0.0;
  options.coating_correction.offset_m = cv::Mat1f(4, 4, 0.25f);
  auto rejected = CorrectKnownRegionDefects(options, &range, nullptr);
  ASSERT_THAT(rejected, IsOk());
  EXPECT_EQ(*rejected, 0);
  EXPECT_FLOAT_EQ(range(0, 0), 4.75f);
  EXPECT_TRUE(std::isnan(range(1, 1)));
}

TEST(KnownRegionDefects, TableOfTheWrongSizeIsAFailedPrecondition) {
  cv::Mat1f range(4, 4, 5.0f);
  KnownRegionDefectOptions options;
  options.coating_correction.offset_m = cv::Mat1f(3, 4, 0.0f);
  EXPECT_THAT(CorrectKnownRegionDefects(options, &range, nullptr),
              StatusIs(absl::StatusCode::kFailedPrecondition, HasSubstr("coating_correction")));
}

TEST(KnownRegionDefects, MasksBothBottomCornersOnly) {
  cv::Mat1f range(20, 30, 5.0f);
  cv::Mat1b reason = cv::Mat1b::zeros(20, 30);
  KnownRegionDefectOptions options;
  options.bottom_corner_radius_px = 4.0;
  auto rejected = CorrectKnownRegionDefects(options, &range, &reason);
  ASSERT_THAT(rejected, IsOk());
  // A quarter disc of radius 4 covers the pixel centres with
  // (c + 0.5)^2 + (rows - r - 0.5)^2 < 16: 4 + 4 + 3 + 2 = 13 per corner.
  EXPECT_EQ(*rejected, 26);
  EXPECT_TRUE(std::isnan(range(19, 0)));
  EXPECT_TRUE(std::isnan(range(19, 29)));
  EXPECT_TRUE(std::isnan(range(16, 0)));
  EXPECT_FALSE(std::isnan(range(15, 0)));
  EXPECT_FALSE(std::isnan(range(0, 0)));
  EXPECT_FALSE(std::isnan(range(19, 15)));
  EXPECT_EQ(reason(19, 0), static_cast<uint8_t>(PixelRejection::kKnownRegionDefect));
}

}  // namespace
}  // namespace locus::core
