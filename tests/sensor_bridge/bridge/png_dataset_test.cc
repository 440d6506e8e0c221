// The PNG directory data set (--source png): what PngDatasetWriter writes
// reads back as the same frame, with any number of legs; a pose file whose
// header or fields are wrong, or an image that is not 16-bit 12-bit data,
// is refused naming the file, line and column.

#include "sensor_bridge/bridge/png_dataset.h"

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "opencv2/imgcodecs.hpp"
#include "proto/conversions.h"
#include "sensor_bridge/bridge/png_frame_source.h"
#include "tests/proto/test_frames.h"
#include "tests/support/status_matchers.h"
#include "tests/support/temp_path.h"

namespace locus::bridge {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;
using ::testing::HasSubstr;

// An empty scratch folder.
std::string TempDir(const std::string& name) {
  const std::string dir = locus::testing::TempPath(name);
  std::filesystem::remove_all(dir);
  return dir;
}

TEST(PngDataset, AWrittenSetReadsBackAsTheSameFrames) {
  const std::string dir = TempDir("png_set");
  const core::RangeFrame frame = locus::testing::MakeTestFrame("set", 42, 1'700'000'000'000, 6, 9);
  {
    auto writer = PngDatasetWriter::Create(dir, 6);
    ASSERT_THAT(writer, IsOk());
    ASSERT_THAT((*writer)->Append(frame), IsOk());
  }
  auto source = PngFrameSource::Open(dir, "");
  ASSERT_THAT(source, IsOk());
  auto read = (*source)->Next();
  ASSERT_THAT(read, IsOk());
  ASSERT_TRUE(read->has_value());
  const core::RangeFrame& back = **read;
  EXPECT_EQ(back.source_id, "png-" + std::filesystem::path(dir).filename().string());
  EXPECT_EQ(back.frame_id, 42u);
  EXPECT_EQ(back.acquired_ns, frame.acquired_ns);
  EXPECT_EQ(back.range_counts, frame.range_counts);
  EXPECT_EQ(back.reflectance, frame.reflectance);
  EXPECT_EQ(back.scanner.azimuth_fov_rad, frame.scanner.azimuth_fov_rad);
  EXPECT_EQ(back.conversion.scale_m_per_count, frame.conversion.scale_m_per_count);
  EXPECT_EQ(back.sensor_temperature_c, frame.sensor_temperature_c);
  EXPECT_TRUE(back.robot.body_in_world.isApprox(frame.robot.body_in_world, 1e-12));
  EXPECT_TRUE(back.sensor_in_world.isApprox(frame.sensor_in_world, 1e-12));
  for (std::size_t i = 0; i < frame.robot.legs.size(); ++i) {
    EXPECT_EQ(back.robot.legs[i].foot_in_body_m, frame.robot.legs[i].foot_in_body_m);
    EXPECT_EQ(back.robot.legs[i].in_contact, frame.robot.legs[i].in_contact);
  }
  auto end = (*source)->Next();
  ASSERT_THAT(end, IsOk());
  EXPECT_FALSE(end->has_value());
  std::filesystem::remove_all(dir);
}

TEST(PngDataset, AnyNumberOfLegColumnsIsParsedIntoTheWireFrame) {
  const std::string dir = TempDir("png_legs");
  core::RangeFrame frame = locus::testing::MakeTestFrame("set", 1, 1'700'000'000'000, 4, 4);
  auto writer = PngDatasetWriter::Create(dir, 6);
  ASSERT_THAT(writer, IsOk());
  ASSERT_THAT((*writer)->Append(frame), IsOk());
  const std::string csv = dir + "/frames.csv";
  std::ifstream in(csv);
  std::string header, line;
  std::getline(in, header);
  std::getline(in, line);
  // Keep two legs of the six: drop the last 16 fields.
  std::vector<std::string> fields = absl::StrSplit(line, ',');
  fields.resize(fields.size() - 16);
  for (const int legs : {0, 2}) {
    std::vector<std::string> kept(fields.begin(), fields.end() - (legs == 0 ? 8 : 0));
    auto wire = ParsePngDatasetLine(absl::StrJoin(kept, ","), legs, dir, "here");
    ASSERT_THAT(wire, IsOk());
    EXPECT_EQ(wire->robot().legs_size(), legs);
  }
  std::filesystem::remove_all(dir);
}

TEST(PngDataset, BadHeadersFieldsAndImagesAreRefusedNamingWhere) {
  const std::string dir = TempDir("png_bad");
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/frames.csv") << "frame_id,time_ns\n";
  EXPECT_THAT(PngFrameSource::Open(dir, ""),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       HasSubstr("frames.csv:1: column 2 must be acquired_ns, got \"time_ns\"")));
  EXPECT_THAT(PngFrameSource::Open(dir + "/none", ""),
              StatusIs(absl::StatusCode::kNotFound, HasSubstr("no pose file")));

  const core::RangeFrame frame = locus::testing::MakeTestFrame("set", 1, 1'700'000'000'000, 4, 4);
  auto writer = PngDatasetWriter::Create(dir, 6);
  ASSERT_THAT(writer, IsOk());
  ASSERT_THAT((*writer)->Append(frame), IsOk());
  std::ifstream in(dir + "/frames.csv");
  std::string header, line;
  std::getline(in, header);
  std::getline(in, line);
  std::vector<std::string> fields = absl::StrSplit(line, ',');
  fields[7] = "one";  // body_qw
  EXPECT_THAT(ParsePngDatasetLine(absl::StrJoin(fields, ","), 6, dir, "f.csv:2"),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       HasSubstr("f.csv:2: column body_qw: \"one\" is not a number")));
  fields.pop_back();
  EXPECT_THAT(
      ParsePngDatasetLine(absl::StrJoin(fields, ","), 6, dir, "f.csv:2"),
      StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("48 fields, the header has 49")));
  // An 8-bit image, and a 16-bit one with a sample beyond 12 bits.
  ASSERT_TRUE(cv::imwrite(dir + "/range/000001.png", cv::Mat1b(4, 4, uint8_t{9})));
  EXPECT_THAT(ParsePngDatasetLine(line, 6, dir, "f.csv:2"),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("is not a 16-bit")));
  ASSERT_TRUE(cv::imwrite(dir + "/range/000001.png", cv::Mat1w(4, 4, uint16_t{5000})));
  EXPECT_THAT(ParsePngDatasetLine(line, 6, dir, "f.csv:2"),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       HasSubstr("pixel (0, 0) is 5000, above 12 bits")));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace locus::bridge
