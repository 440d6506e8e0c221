#include "storage/frame_store.h"

#include <algorithm>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/proto/test_frames.h"
#include "tests/storage/temp_dir.h"
#include "tests/support/status_matchers.h"

namespace locus::storage {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::MakeTestFrame;
using ::locus::testing::StatusIs;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

MATCHER_P3(SummaryIs, source_id, frame_id, acquired_ns, "") {
  return arg.key.source_id == source_id && arg.key.frame_id == frame_id &&
         arg.acquired_ns == acquired_ns;
}

void ExpectSameFrame(const core::RangeFrame& a, const core::RangeFrame& b) {
  EXPECT_EQ(a.source_id, b.source_id);
  EXPECT_EQ(a.frame_id, b.frame_id);
  EXPECT_EQ(a.acquired_ns, b.acquired_ns);
  EXPECT_EQ(a.scanner.rows, b.scanner.rows);
  EXPECT_EQ(a.scanner.cols, b.scanner.cols);
  EXPECT_EQ(a.scanner.azimuth_fov_rad, b.scanner.azimuth_fov_rad);
  EXPECT_EQ(a.conversion.scale_m_per_count, b.conversion.scale_m_per_count);
  EXPECT_EQ(a.range_counts, b.range_counts);
  EXPECT_EQ(a.reflectance, b.reflectance);
  EXPECT_TRUE(a.sensor_in_world.matrix().isApprox(b.sensor_in_world.matrix(), 1e-12));
  EXPECT_TRUE(a.sensor_in_body.matrix().isApprox(b.sensor_in_body.matrix(), 1e-12));
  EXPECT_TRUE(a.robot.body_in_world.matrix().isApprox(b.robot.body_in_world.matrix(), 1e-12));
  for (int leg = 0; leg < core::kLegCount; ++leg) {
    EXPECT_EQ(a.robot.legs[leg].foot_in_body_m, b.robot.legs[leg].foot_in_body_m);
    EXPECT_EQ(a.robot.legs[leg].in_contact, b.robot.legs[leg].in_contact);
  }
  EXPECT_EQ(a.sensor_temperature_c, b.sensor_temperature_c);
}

// Each back end, opened through the --store flag syntax.
class FrameStoreTest : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    spec_ = GetParam() == "memory" ? "memory" : "rocksdb:" + dir_.path() + "/db";
    absl::StatusOr<std::unique_ptr<FrameStore>> store = OpenFrameStore(spec_);
    ASSERT_THAT(store, IsOk());
    store_ = *std::move(store);
  }

  locus::testing::TempDir dir_;
  std::string spec_;
  std::unique_ptr<FrameStore> store_;
};

TEST_P(FrameStoreTest, PutThenGetReturnsTheFrame) {
  const core::RangeFrame frame = MakeTestFrame("scanner-a", 7, 1000);
  ASSERT_THAT(store_->Put(frame), IsOk());
  const absl::StatusOr<core::RangeFrame> got = store_->Get({"scanner-a", 7});
  ASSERT_THAT(got, IsOk());
  ExpectSameFrame(*got, frame);
}

TEST_P(FrameStoreTest, PutOfANewKeyReturnsTrue) {
  EXPECT_EQ(store_->Put(MakeTestFrame("scanner-a", 1, 10)).value_or(false), true);
}

TEST_P(FrameStoreTest, DuplicatePutIsHarmlessAndReturnsFalse) {
  const core::RangeFrame first = MakeTestFrame("scanner-a", 7, 1000, 24, 40, /*seed=*/1);
  ASSERT_EQ(store_->Put(first).value_or(false), true);
  // Same key, different content: refused as a duplicate, the stored frame stays.
  const core::RangeFrame second = MakeTestFrame("scanner-a", 7, 2000, 24, 40, /*seed=*/2);
  const absl::StatusOr<bool> again = store_->Put(second);
  ASSERT_THAT(again, IsOk());
  EXPECT_FALSE(*again);
  const absl::StatusOr<core::RangeFrame> got = store_->Get({"scanner-a", 7});
  ASSERT_THAT(got, IsOk());
  ExpectSameFrame(*got, first);
  EXPECT_THAT(store_->List().value(), ElementsAre(SummaryIs("scanner-a", 7u, 1000)));
}

TEST_P(FrameStoreTest, GetOfAnUnknownKeyIsNotFound) {
  ASSERT_THAT(store_->Put(MakeTestFrame("scanner-a", 7, 1000)), IsOk());
  EXPECT_THAT(store_->Get({"scanner-a", 8}), StatusIs(absl::StatusCode::kNotFound));
  EXPECT_THAT(store_->Get({"scanner-b", 7}), StatusIs(absl::StatusCode::kNotFound));
}

TEST_P(FrameStoreTest, InvalidFrameIsRefusedAndNotStored) {
  core::RangeFrame frame = MakeTestFrame("scanner-a", 7, 1000);
  frame.range_counts.pop_back();
  EXPECT_THAT(store_->Put(frame),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("range_counts")));
  EXPECT_THAT(store_->Get({"scanner-a", 7}), StatusIs(absl::StatusCode::kNotFound));
  EXPECT_TRUE(store_->List().value().empty());
}

TEST_P(FrameStoreTest, ListIsNewestFirstWithTiesByLargerFrameId) {
  ASSERT_THAT(store_->Put(MakeTestFrame("a", 1, 300)), IsOk());
  ASSERT_THAT(store_->Put(MakeTestFrame("a", 2, 100)), IsOk());
  ASSERT_THAT(store_->Put(MakeTestFrame("b", 5, 200)), IsOk());
  ASSERT_THAT(store_->Put(MakeTestFrame("b", 9, 200)), IsOk());
  ASSERT_THAT(store_->Put(MakeTestFrame("a", 3, -50)), IsOk());
  EXPECT_THAT(store_->List().value(),
              ElementsAre(SummaryIs("a", 1u, 300), SummaryIs("b", 9u, 200), SummaryIs("b", 5u, 200),
                          SummaryIs("a", 2u, 100), SummaryIs("a", 3u, -50)));
}

TEST_P(FrameStoreTest, FrameIdsAndSourcesDoNotCollide) {
  // Sources that are prefixes of one another, and ids using all 8 bytes.
  const std::vector<std::pair<std::string, uint64_t>> keys = {
      {"a", 1}, {"ab", 1}, {"a", 256}, {"a", ~uint64_t{0}}, {"b", 0}};
  for (std::size_t i = 0; i < keys.size(); ++i) {
    ASSERT_THAT(store_->Put(MakeTestFrame(keys[i].first, keys[i].second, static_cast<int64_t>(i), 4,
                                          4, /*seed=*/i)),
                IsOk());
  }
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const absl::StatusOr<core::RangeFrame> got = store_->Get({keys[i].first, keys[i].second});
    ASSERT_THAT(got, IsOk());
    ExpectSameFrame(*got, MakeTestFrame(keys[i].first, keys[i].second, static_cast<int64_t>(i), 4,
                                        4, /*seed=*/i));
  }
  EXPECT_EQ(store_->List().value().size(), keys.size());
}

TEST_P(FrameStoreTest, ConcurrentPutsFromSeveralThreadsAllLand) {
  constexpr int kThreads = 8;
  constexpr int kFramesPerThread = 12;
  std::vector<std::thread> threads;
  std::vector<int> newly_stored(kThreads, 0);
  std::vector<int> failures(kThreads, 0);
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < kFramesPerThread; ++i) {
        // Every thread also re-sends its neighbour's frames: duplicates race.
        for (const int owner : {t, (t + 1) % kThreads}) {
          const uint64_t id = static_cast<uint64_t>(owner * kFramesPerThread + i);
          const absl::StatusOr<bool> put = store_->Put(MakeTestFrame(
              "s", id, static_cast<int64_t>(id) * 10, 8, 8, static_cast<uint32_t>(id)));
          if (!put.ok()) {
            ++failures[t];
          } else if (*put) {
            ++newly_stored[t];
          }
        }
      }
    });
  }
  for (std::thread& thread : threads) thread.join();

  int total_new = 0;
  for (int t = 0; t < kThreads; ++t) {
    EXPECT_EQ(failures[t], 0);
    total_new += newly_stored[t];
  }
  EXPECT_EQ(total_new, kThreads * kFramesPerThread);  // each key stored exactly once
  const std::vector<FrameSummary> list = store_->List().value();
  ASSERT_EQ(list.size(), static_cast<std::size_t>(kThreads * kFramesPerThread));
  EXPECT_TRUE(std::is_sorted(list.begin(), list.end(), [](const auto& a, const auto& b) {
    return a.acquired_ns > b.acquired_ns;
  }));
  for (const FrameSummary& summary : list) {
    EXPECT_THAT(store_->Get(summary.key), IsOk());
  }
}

INSTANTIATE_TEST_SUITE_P(BackEnds, FrameStoreTest, ::testing::Values("memory", "rocksdb"),
                         [](const auto& info) { return info.param; });

TEST(OpenFrameStoreTest, UnknownSpecIsInvalidArgumentNamingTheFlag) {
  for (const char* spec : {"", "redis:foo", "rocksdb:", "Memory", "rocksdb"}) {
    EXPECT_THAT(OpenFrameStore(spec),
                StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--store")))
        << spec;
  }
}

}  // namespace
}  // namespace locus::storage
