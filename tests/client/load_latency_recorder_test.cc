// The load tester's latency figures: exact nearest-rank quantiles, merged
// slots, the histogram and the status tally.

#include <algorithm>
#include <numeric>
#include <random>
#include <vector>

#include "client/load/latency_recorder.h"
#include "gtest/gtest.h"

namespace locus::load {
namespace {

TEST(LoadLatencyRecorder, QuantilesAreTheNearestRankOfEverySampleWhateverTheOrder) {
  std::vector<double> samples(1000);
  std::iota(samples.begin(), samples.end(), 1.0);  // 1 .. 1000 ms
  std::shuffle(samples.begin(), samples.end(), std::mt19937(7));
  LatencyRecorder recorder;
  for (double ms : samples) recorder.Record({ms, absl::StatusCode::kOk});
  EXPECT_EQ(recorder.count(), 1000u);
  EXPECT_EQ(recorder.Quantile(0.0), 1.0);
  EXPECT_EQ(recorder.Quantile(0.5), 500.0);
  EXPECT_EQ(recorder.Quantile(0.9), 900.0);
  EXPECT_EQ(recorder.Quantile(0.99), 990.0);
  EXPECT_EQ(recorder.Quantile(0.999), 999.0);
  EXPECT_EQ(recorder.Quantile(1.0), 1000.0);
  EXPECT_DOUBLE_EQ(recorder.Mean(), 500.5);
}

TEST(LoadLatencyRecorder, MergedSlotsGiveTheFiguresOfAllTheirSamples) {
  LatencyRecorder a, b, whole;
  for (int i = 0; i < 300; ++i) {
    const RequestOutcome outcome{
        0.5 * i, i % 10 == 0 ? absl::StatusCode::kResourceExhausted : absl::StatusCode::kOk};
    (i % 3 == 0 ? a : b).Record(outcome);
    whole.Record(outcome);
  }
  a.Merge(b);
  EXPECT_EQ(a.count(), whole.count());
  for (double q : {0.0, 0.1, 0.5, 0.99, 1.0}) {
    EXPECT_EQ(a.Quantile(q), whole.Quantile(q)) << q;
  }
  EXPECT_EQ(a.codes(), whole.codes());
  EXPECT_EQ(a.codes().at("OK"), 270u);
  EXPECT_EQ(a.codes().at("RESOURCE_EXHAUSTED"), 30u);
  EXPECT_EQ(a.errors(), 30u);
}

TEST(LoadLatencyRecorder, HistogramSpansFastestToSlowestAndCountsEveryRequest) {
  LatencyRecorder recorder;
  std::mt19937 random(3);
  std::exponential_distribution<double> latency(0.5);
  for (int i = 0; i < 5000; ++i) recorder.Record({1.0 + latency(random), absl::StatusCode::kOk});
  const auto histogram = recorder.Histogram(10);
  ASSERT_EQ(histogram.size(), 10u);
  uint64_t total = 0;
  for (size_t b = 0; b < histogram.size(); ++b) {
    total += histogram[b].second;
    if (b > 0) {
      EXPECT_GT(histogram[b].first, histogram[b - 1].first);
    }
  }
  EXPECT_EQ(total, 5000u);
  EXPECT_DOUBLE_EQ(histogram.back().first, recorder.Quantile(1.0));
  EXPECT_GT(histogram.front().second, histogram.back().second);  // exponential: mass at the left
}

TEST(LoadLatencyRecorder, EmptyRunReportsZerosAndNoHistogram) {
  LatencyRecorder recorder;
  EXPECT_EQ(recorder.Quantile(0.5), 0.0);
  EXPECT_EQ(recorder.Mean(), 0.0);
  EXPECT_TRUE(recorder.Histogram(10).empty());
  EXPECT_EQ(recorder.errors(), 0u);
}

}  // namespace
}  // namespace locus::load
