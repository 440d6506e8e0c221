#include "server/preprocess_config.h"

#include <filesystem>
#include <fstream>
#include <string>

#include "core/preprocessing/known_region_defects.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/storage/temp_dir.h"
#include "tests/support/status_matchers.h"

namespace locus::server {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;
using ::testing::HasSubstr;

constexpr char kHexapod[] =
    "LOCUS-LEG-GEOMETRY 1\n"
    "radius_m 0.1   # a thick leg\n"
    "margin_m 0.02\n"
    "\n"
    "margin_px 2\n"
    "hip 0 1.2 0.6 0.1\n"
    "hip 1 1.2 -0.6 0.1\n"
    "hip 2 0 0.6 0.1\n"
    "hip 3 0 -0.6 0.1\n"
    "hip 4 -1.2 0.6 0.1\n"
    "hip 5 -1.2 -0.6 0.1\n";

class PreprocessConfigTest : public ::testing::Test {
 protected:
  std::string Write(const std::string& name, const std::string& contents) {
    const std::string path = dir_.path() + "/" + name;
    std::ofstream(path) << contents;
    return path;
  }
  locus::testing::TempDir dir_;
};

TEST_F(PreprocessConfigTest, LegGeometryFileSetsEveryFieldAndEnablesMasking) {
  const absl::StatusOr<core::LegMaskOptions> legs = LoadLegGeometryFile(Write("legs", kHexapod));
  ASSERT_THAT(legs, IsOk());
  EXPECT_TRUE(legs->enabled);
  EXPECT_EQ(legs->geometry.radius_m, 0.1);
  EXPECT_EQ(legs->margin_m, 0.02);
  EXPECT_EQ(legs->margin_px, 2.0);
  EXPECT_EQ(legs->geometry.hip_in_body_m[0], Eigen::Vector3d(1.2, 0.6, 0.1));
  EXPECT_EQ(legs->geometry.hip_in_body_m[5], Eigen::Vector3d(-1.2, -0.6, 0.1));
}

TEST_F(PreprocessConfigTest, OptionalMarginsKeepTheirDefaults) {
  std::string text = kHexapod;
  text.erase(text.find("margin_m"), std::string("margin_m 0.02\n").size());
  const absl::StatusOr<core::LegMaskOptions> legs = LoadLegGeometryFile(Write("legs", text));
  ASSERT_THAT(legs, IsOk());
  EXPECT_EQ(legs->margin_m, core::LegMaskOptions().margin_m);
}

TEST_F(PreprocessConfigTest, LegGeometryHoldsAnyNumberOfLegs) {
  const std::string quadruped =
      "LOCUS-LEG-GEOMETRY 1\nradius_m 0.05\n"
      "hip 0 0.4 0.2 0\nhip 1 0.4 -0.2 0\nhip 2 -0.4 0.2 0\nhip 3 -0.4 -0.2 0\n";
  const absl::StatusOr<core::LegMaskOptions> legs = LoadLegGeometryFile(Write("legs", quadruped));
  ASSERT_THAT(legs, IsOk());
  ASSERT_EQ(legs->geometry.hip_in_body_m.size(), 4u);
  EXPECT_EQ(legs->geometry.hip_in_body_m[3], Eigen::Vector3d(-0.4, -0.2, 0.0));
}

TEST_F(PreprocessConfigTest, MalformedLegGeometryNamesTheFileAndLine) {
  const std::string header = "LOCUS-LEG-GEOMETRY 1\n";
  const std::string path = dir_.path() + "/legs";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"", ": empty"},
      {"LOCUS-LEG-GEOMETRY 2\n", ":1: expected the header"},
      {header + "radius_m -1\n", ":2: radius_m"},
      {header + "radius_m 0.1 0.2\n", ":2: radius_m"},
      {header + "margin_px lots\n", ":2: margin_px"},
      {header + "hip 16 0 0 0\n", ":2: hip"},
      {header + "hip 0 0 0\n", ":2: hip"},
      {header + "hip 0 0 0 inf\n", ":2: hip"},
      {header + "hip 0 0 0 0\nhip 0 1 1 1\n", ":3: hip 0 given twice"},
      {header + "knee 0 0 0 0\n", ":2: unknown field \"knee\""},
      {header + "hip 0 0 0 0\n", ": radius_m missing"},
      {header + "radius_m 0.1\nhip 1 0 0 0\n", ": hip 0 missing"},
      {header + "radius_m 0.1\n", ": no hip line"},
  };
  for (const auto& [text, expected] : cases) {
    EXPECT_THAT(LoadLegGeometryFile(Write("legs", text)),
                StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr(path + expected)))
        << text;
  }
  EXPECT_THAT(LoadLegGeometryFile(dir_.path() + "/none"), StatusIs(absl::StatusCode::kNotFound));
}

TEST_F(PreprocessConfigTest, ApplyLoadsTheCoatingTableAndTheLegs) {
  cv::Mat1f offsets(4, 5, 0.25f);
  const std::string table = dir_.path() + "/coating";
  ASSERT_THAT(core::WriteRangeCorrectionTable(table, offsets), IsOk());
  core::PreprocessOptions options;
  ASSERT_THAT(ApplyPreprocessConfigFiles(table, Write("legs", kHexapod), &options), IsOk());
  EXPECT_EQ(options.known_region_defects.coating_correction.offset_m.rows, 4);
  EXPECT_EQ(options.known_region_defects.coating_correction.offset_m(3, 4), 0.25f);
  EXPECT_TRUE(options.legs.enabled);
}

TEST_F(PreprocessConfigTest, ApplyWithNoFilesChangesNothing) {
  core::PreprocessOptions options;
  ASSERT_THAT(ApplyPreprocessConfigFiles("", "", &options), IsOk());
  EXPECT_TRUE(options.known_region_defects.coating_correction.identity());
  EXPECT_FALSE(options.legs.enabled);
}

TEST_F(PreprocessConfigTest, ApplyErrorsNameTheFlag) {
  core::PreprocessOptions options;
  EXPECT_THAT(ApplyPreprocessConfigFiles(dir_.path() + "/none", "", &options),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--range_correction_file")));
  EXPECT_THAT(ApplyPreprocessConfigFiles(Write("bad", "not a table\n"), "", &options),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--range_correction_file")));
  EXPECT_THAT(ApplyPreprocessConfigFiles("", Write("bad", "nope\n"), &options),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--leg_geometry")));
}

}  // namespace
}  // namespace locus::server
