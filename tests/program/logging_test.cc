#include "program/logging.h"

#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace locus::program {
namespace {

TEST(LogFormat, JsonMembersEscapeTextSoOneEventStaysOneLine) {
  const std::string json = FormatLogEvent(LogFormat::kJson, "rpc",
                                          {{"request_id", "ab12"},
                                           {"message", "bad \"field\"\nnext\\line\x01"},
                                           {"frames", 3},
                                           {"ms", 2.5},
                                           {"ok", true},
                                           {"size", uint64_t{18446744073709551615u}}});
  EXPECT_EQ(json,
            R"("event":"rpc","request_id":"ab12","message":"bad \"field\"\nnext\\line\u0001",)"
            R"("frames":3,"ms":2.5,"ok":true,"size":18446744073709551615)");
}

TEST(LogFormat, TextQuotesValuesThatWouldSplitTheLine) {
  EXPECT_EQ(FormatLogEvent(LogFormat::kText, "store_opened",
                           {{"store", "rocksdb:/var/lib/locus"},
                            {"frames", 600},
                            {"message", "two words"},
                            {"empty", ""}}),
            R"(store_opened store=rocksdb:/var/lib/locus frames=600 message="two words" empty="")");
}

TEST(LogFormat, NonFiniteNumbersAreJsonNull) {
  EXPECT_EQ(FormatLogEvent(LogFormat::kJson, "e", {{"x", 1.0 / 0.0}}), R"("event":"e","x":null)");
}

}  // namespace
}  // namespace locus::program
