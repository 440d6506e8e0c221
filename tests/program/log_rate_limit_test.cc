#include "program/log_rate_limit.h"

#include "gtest/gtest.h"

namespace locus::program {
namespace {

const absl::Time kStart = absl::FromUnixSeconds(1'800'000'000);

TEST(LogRateLimit, AtMostNLinesASecondPerKeyAndTheNextWindowsFirstLineCountsTheRest) {
  LogRateLimit limit(3);
  for (int i = 0; i < 3; ++i) {
    const LogRateLimit::Admission admitted = limit.Admit("UNAUTHENTICATED", kStart);
    EXPECT_TRUE(admitted.log) << i;
    EXPECT_EQ(admitted.suppressed, 0u) << i;
  }
  // A flood within the same second logs nothing more.
  for (int i = 0; i < 1000; ++i) {
    EXPECT_FALSE(limit.Admit("UNAUTHENTICATED", kStart + absl::Milliseconds(i % 999)).log) << i;
  }
  // The other key has its own budget.
  EXPECT_TRUE(limit.Admit("PERMISSION_DENIED", kStart + absl::Milliseconds(500)).log);

  const LogRateLimit::Admission next = limit.Admit("UNAUTHENTICATED", kStart + absl::Seconds(1));
  EXPECT_TRUE(next.log);
  EXPECT_EQ(next.suppressed, 1000u);
  EXPECT_EQ(limit.Admit("UNAUTHENTICATED", kStart + absl::Seconds(1)).suppressed, 0u)
      << "counted once";
}

TEST(LogRateLimit, SuppressedLinesAreCountedAcrossQuietWindowsUntilOneIsLogged) {
  LogRateLimit limit(1);
  EXPECT_TRUE(limit.Admit("k", kStart).log);
  EXPECT_FALSE(limit.Admit("k", kStart).log);
  EXPECT_FALSE(limit.Admit("k", kStart).log);
  const LogRateLimit::Admission later = limit.Admit("k", kStart + absl::Minutes(5));
  EXPECT_TRUE(later.log);
  EXPECT_EQ(later.suppressed, 2u);
}

TEST(LogRateLimit, ANewWindowStartsAtTheFirstEventAfterTheLastOneEnded) {
  LogRateLimit limit(2);
  EXPECT_TRUE(limit.Admit("k", kStart).log);
  EXPECT_TRUE(limit.Admit("k", kStart + absl::Milliseconds(999)).log);
  EXPECT_FALSE(limit.Admit("k", kStart + absl::Milliseconds(999)).log);
  EXPECT_TRUE(limit.Admit("k", kStart + absl::Milliseconds(1000)).log);
  EXPECT_TRUE(limit.Admit("k", kStart + absl::Milliseconds(1500)).log);
  EXPECT_FALSE(limit.Admit("k", kStart + absl::Milliseconds(1999)).log);
}

}  // namespace
}  // namespace locus::program
