#include "client/command_line.h"

#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/support/status_matchers.h"

ABSL_FLAG(int32_t, test_max_images, 0, "an int flag");
ABSL_FLAG(std::string, test_polygon, "", "a string flag");
ABSL_FLAG(bool, test_verbose, false, "a bool flag");

namespace locus::client {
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

}  // namespace
}  // namespace locus::client
