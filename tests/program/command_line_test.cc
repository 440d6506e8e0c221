#include "program/command_line.h"

#include <fstream>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/support/status_matchers.h"

ABSL_FLAG(int32_t, test_max_images, 0, "an int flag");
ABSL_FLAG(std::string, test_polygon, "", "a string flag");
ABSL_FLAG(bool, test_verbose, false, "a bool flag");

namespace locus::program {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

absl::StatusOr<std::vector<std::string>> Prepared(std::vector<std::string> args) {
  std::vector<char*> argv;
  for (std::string& arg : args) argv.push_back(arg.data());
  absl::StatusOr<CommandLine> line =
      CommandLine::Prepare(static_cast<int>(argv.size()), argv.data());
  if (!line.ok()) return line.status();
  std::vector<std::string> out;
  char** prepared = line->argv();
  for (int i = 0; i < line->argc(); ++i) out.emplace_back(prepared[i]);
  return out;
}

TEST(CommandLine, HyphensInFlagNamesBecomeUnderscores) {
  auto args = Prepared({"prog", "map", "--test-max-images=3", "--test-polygon", "-1,-1;1,-1;1,1",
                        "-test-verbose", "--", "--not-a-flag"});
  ASSERT_THAT(args, IsOk());
  EXPECT_THAT(*args, ElementsAre("prog", "map", "--test_max_images=3", "--test_polygon",
                                 "-1,-1;1,-1;1,1", "-test_verbose", "--", "--not-a-flag"));
}

TEST(CommandLine, UnknownFlagIsNamedAsTyped) {
  EXPECT_THAT(
      Prepared({"prog", "--max-imagez=3"}),
      StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--max-imagez: unknown flag")));
}

TEST(CommandLine, BadValueIsNamed) {
  EXPECT_THAT(Prepared({"prog", "--test-max-images", "many"}),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--test-max-images")));
  EXPECT_THAT(Prepared({"prog", "--test_verbose=perhaps"}),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--test_verbose")));
}

TEST(CommandLine, MissingValueIsNamed) {
  EXPECT_THAT(Prepared({"prog", "--test-polygon"}),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--test-polygon: missing")));
}

TEST(CommandLine, NegatedBoolAndUsageFlagsPass) {
  EXPECT_THAT(Prepared({"prog", "--notest_verbose", "--test-verbose=false"}), IsOk());
  EXPECT_THAT(Prepared({"prog", "--helpfull"}), IsOk());
}

TEST(CommandLine, FlagFilesAreCheckedNamingFileAndLine) {
  const std::string path = ::testing::TempDir() + "/command_line_test.flags";
  std::ofstream(path) << "# a comment\n\n--test_max_images=4\n--test_polygon=0,0;1,0;1,1\n"
                         "--test_max_images=lots\n";
  EXPECT_THAT(Prepared({"prog", "--flagfile=" + path}),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       HasSubstr(path + ":5: --test_max_images: bad value")));
  std::ofstream(path) << "--test_max_images=4\n--no_such_flag=1\n";
  EXPECT_THAT(Prepared({"prog", "--flagfile", path}),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       HasSubstr(path + ":2: --no_such_flag: unknown flag")));
  std::ofstream(path) << "--test_max_images=4\n";
  EXPECT_THAT(Prepared({"prog", "--flagfile=" + path}), IsOk());
  EXPECT_THAT(Prepared({"prog", "--flagfile=/no/such/file"}),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("/no/such/file")));
}

}  // namespace
}  // namespace locus::program
