// The token file (server/auth/token_table.h): its format, what it grants,
// and that only hashes of tokens are in it.

#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/auth/token_table.h"
#include "tests/support/status_matchers.h"

namespace locus::server::auth {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;
using ::testing::HasSubstr;

constexpr char kBridgeToken[] = "bridge-token-0123456789";
constexpr char kPlannerToken[] = "planner-token-0123456789";

std::string Line(const std::string& name, const std::string& token, const std::string& grant) {
  return name + " " + HashToken(token) + " " + grant + "\n";
}

TEST(AuthTokenFile, HashIsSha256OfTheTokensBytesInLowercaseHex) {
  // FIPS 180-2's test vector for "abc".
  EXPECT_EQ(HashToken("abc"),
            "sha256:ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(AuthTokenFile, GrantsEachTokenItsRolesAndSources) {
  const std::string text = std::string(kTokenFileMagic) + "\n# comment\n\n" +
                           Line("bridge", kBridgeToken, "roles=ingest sources=A,B  # robot") +
                           Line("planner", kPlannerToken, "roles=read,admin");
  absl::StatusOr<TokenTable> table = TokenTable::Parse(text, "tokens");
  ASSERT_THAT(table, IsOk());
  EXPECT_EQ(table->size(), 2u);

  const auto bridge = table->Find(kBridgeToken);
  ASSERT_NE(bridge, nullptr);
  EXPECT_EQ(bridge->name, "bridge");
  EXPECT_TRUE(bridge->Has(Role::kIngest));
  EXPECT_FALSE(bridge->Has(Role::kRead));
  EXPECT_FALSE(bridge->Has(Role::kAdmin));
  EXPECT_TRUE(bridge->MayWrite("A"));
  EXPECT_TRUE(bridge->MayWrite("B"));
  EXPECT_FALSE(bridge->MayWrite("C"));
  EXPECT_FALSE(bridge->MayWrite(""));

  const auto planner = table->Find(kPlannerToken);
  ASSERT_NE(planner, nullptr);
  EXPECT_EQ(planner->RoleNames(), "read,admin");
  EXPECT_FALSE(planner->MayWrite("A"));

  EXPECT_EQ(table->Find("planner-token-012345678"), nullptr);  // one character short
  EXPECT_EQ(table->Find(HashToken(kPlannerToken)), nullptr);   // the hash is not the token
}

TEST(AuthTokenFile, StarGrantsEverySource) {
  const auto table = TokenTable::Parse(
      std::string(kTokenFileMagic) + "\n" + Line("any", kBridgeToken, "roles=ingest sources=*"),
      "tokens");
  ASSERT_THAT(table, IsOk());
  EXPECT_TRUE(table->Find(kBridgeToken)->MayWrite("whatever"));
}

TEST(AuthTokenFile, MalformedLinesAreRefusedNamingFileAndLine) {
  const std::string magic = std::string(kTokenFileMagic) + "\n";
  const std::string hash = HashToken(kBridgeToken);
  const struct {
    std::string text;
    std::string message;
  } cases[] = {
      {"", "tokens: empty"},
      {"LOCUS-TOKENS 2\n", "tokens:1: expected the header"},
      {magic + "bridge " + kBridgeToken + " roles=read\n", "tokens:2: expected sha256:"},
      {magic + "bridge sha256:abc roles=read\n", "tokens:2: expected sha256:"},
      {magic + "bridge " + hash + "\n", "tokens:2: roles=...: missing"},
      {magic + "bridge " + hash + " roles=write\n", "tokens:2: roles: unknown role 'write'"},
      {magic + "bridge " + hash + " roles=ingest\n", "tokens:2: sources=...: required"},
      {magic + "bridge " + hash + " roles=read sources=A\n", "tokens:2: sources=...: only"},
      {magic + "bridge " + hash + " roles=ingest sources=A,,B\n", "empty source id"},
      {magic + "bridge " + hash + " roles=read extra\n", "tokens:2: unexpected 'extra'"},
      {magic + "bri/dge " + hash + " roles=read\n", "tokens:2: the name may hold only"},
      {magic + Line("a", kBridgeToken, "roles=read") + Line("a", kPlannerToken, "roles=read"),
       "tokens:3: the name 'a' is used twice"},
      {magic + Line("a", kBridgeToken, "roles=read") + Line("b", kBridgeToken, "roles=admin"),
       "tokens:3: this token's hash is on an earlier line too"},
  };
  for (const auto& c : cases) {
    EXPECT_THAT(TokenTable::Parse(c.text, "tokens"),
                StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr(c.message)))
        << c.text;
  }
}

TEST(AuthTokenFile, AMissingFileIsNotFound) {
  EXPECT_THAT(TokenTable::Load("/nonexistent/locus/tokens"),
              StatusIs(absl::StatusCode::kNotFound, HasSubstr("/nonexistent/locus/tokens")));
}

TEST(AuthTokenFile, TokenSyntaxIsPrintableAsciiOfSixteenCharactersOrMore) {
  EXPECT_THAT(CheckTokenSyntax("0123456789abcdef"), IsOk());
  EXPECT_THAT(CheckTokenSyntax("0123456789abcde"), StatusIs(absl::StatusCode::kInvalidArgument));
  EXPECT_THAT(CheckTokenSyntax("0123456789 abcdef"),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("without spaces")));
  EXPECT_THAT(CheckTokenSyntax(std::string(kMaxTokenLength + 1, 'x')),
              StatusIs(absl::StatusCode::kInvalidArgument));
}

}  // namespace
}  // namespace locus::server::auth
