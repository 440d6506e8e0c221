#include "storage/frame_store.h"

#include <algorithm>
#include <atomic>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/proto/test_frames.h"
#include "tests/storage/stored_frames.h"
#include "tests/storage/temp_dir.h"
#include "tests/support/status_matchers.h"
#ifdef LOCUS_HAVE_POSTGRES
#include "tests/support/test_postgres.h"
#endif

namespace locus::storage {
namespace {

using ::locus::testing::ExpectSameFrame;
using ::locus::testing::IsOk;
using ::locus::testing::MakeStoredFrame;
using ::locus::testing::StatusIs;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

MATCHER_P3(SummaryIs, source_id, frame_id, acquired_ns, "") {
  return arg.key.source_id == source_id && arg.key.frame_id == frame_id &&
         arg.acquired_ns == acquired_ns;
}

// Each back end, opened through the --store flag syntax.
class FrameStoreTest : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    spec_ = NewSpec("db");
    Reopen({});
  }

  // The --store value of a new empty store (rocksdb: the directory `name`;
  // postgres: a new database in the tests' cluster).
  std::string NewSpec(const std::string& name) {
    if (GetParam() == "memory") return "memory";
    if (GetParam() == "rocksdb") return "rocksdb:" + dir_.path() + "/" + name;
#ifdef LOCUS_HAVE_POSTGRES
    absl::StatusOr<locus::testing::TestPostgres*> cluster = locus::testing::TestPostgres::Shared();
    EXPECT_THAT(cluster, IsOk());
    if (!cluster.ok()) return "postgres:unavailable";
    auto database = (*cluster)->NewDatabase();
    EXPECT_THAT(database, IsOk());
    if (!database.ok()) return "postgres:unavailable";
    databases_.push_back(*std::move(database));
    return "postgres:" + databases_.back()->uri();
#else
    return "";
#endif
  }

  void TearDown() override {
    store_.reset();  // before its database is dropped
  }

  // A fresh store (rocksdb: the same directory) with a retention policy,
  // receiving frames at now_ns_.
  void Reopen(const RetentionPolicy& retention) {
    store_.reset();
    absl::StatusOr<std::unique_ptr<FrameStore>> store =
        OpenFrameStore(spec_, {retention, [this] { return now_ns_.load(); }});
    ASSERT_THAT(store, IsOk());
    store_ = *std::move(store);
  }

  locus::testing::TempDir dir_;
#ifdef LOCUS_HAVE_POSTGRES
  std::vector<std::unique_ptr<locus::testing::TestPostgres::Database>> databases_;
#endif
  std::string spec_;
  std::unique_ptr<FrameStore> store_;
  // The server's clock the store stamps receive times with.
  std::atomic<int64_t> now_ns_{1'700'000'000'000'000'000};
};

TEST_P(FrameStoreTest, PutThenGetReturnsTheFrame) {
  const core::PreprocessedFrame frame = MakeStoredFrame("scanner-a", 7, 1000);
  ASSERT_THAT(store_->Put(frame), IsOk());
  const absl::StatusOr<core::PreprocessedFrame> got = store_->Get({"scanner-a", 7});
  ASSERT_THAT(got, IsOk());
  ExpectSameFrame(*got, frame);
}

TEST_P(FrameStoreTest, GetStoredGivesTheFrameWithItsReceiveTimeAndRecordSize) {
  const core::PreprocessedFrame frame = MakeStoredFrame("scanner-a", 7, 1000);
  now_ns_ += 12345;
  const absl::StatusOr<PutResult> put = store_->Put(frame);
  ASSERT_THAT(put, IsOk());
  const absl::StatusOr<StoredFrame> got = store_->GetStored({"scanner-a", 7});
  ASSERT_THAT(got, IsOk());
  ExpectSameFrame(got->frame, frame);
  EXPECT_EQ(got->info.key, (FrameKey{"scanner-a", 7}));
  EXPECT_EQ(got->info.received_ns, now_ns_.load());
  EXPECT_EQ(got->info.stored_bytes, put->record_bytes);
  EXPECT_GT(got->info.stored_bytes, 0u);
  EXPECT_EQ(got->info.valid_pixels, frame.valid_pixels);
  EXPECT_TRUE(absl::IsNotFound(store_->GetStored({"scanner-a", 8}).status()));
}

TEST_P(FrameStoreTest, PutOfANewKeyReturnsTrue) {
  const absl::StatusOr<PutResult> put = store_->Put(MakeStoredFrame("scanner-a", 1, 10));
  ASSERT_THAT(put, IsOk());
  EXPECT_TRUE(put->newly_stored);
  EXPECT_TRUE(put->evicted.empty());
}

TEST_P(FrameStoreTest, IdenticalResendIsAHarmlessDuplicate) {
  const core::PreprocessedFrame frame = MakeStoredFrame("scanner-a", 7, 1000, 24, 40, /*seed=*/1);
  ASSERT_TRUE(store_->Put(frame).value().newly_stored);
  const absl::StatusOr<PutResult> again = store_->Put(frame);
  ASSERT_THAT(again, IsOk());
  EXPECT_FALSE(again->newly_stored);
  EXPECT_TRUE(again->evicted.empty());
  EXPECT_EQ(store_->Usage().frames, 1u);
}

TEST_P(FrameStoreTest, SameKeyWithOtherContentIsAlreadyExistsAndKeepsTheStoredFrame) {
  const core::PreprocessedFrame first = MakeStoredFrame("scanner-a", 7, 1000, 24, 40, /*seed=*/1);
  ASSERT_TRUE(store_->Put(first).value().newly_stored);
  // Other samples, then only another acquisition time: both conflict.
  for (const core::PreprocessedFrame& other :
       {MakeStoredFrame("scanner-a", 7, 1000, 24, 40, /*seed=*/2),
        MakeStoredFrame("scanner-a", 7, 2000, 24, 40, /*seed=*/1)}) {
    EXPECT_THAT(store_->Put(other),
                StatusIs(absl::StatusCode::kAlreadyExists, HasSubstr("scanner-a/7")));
  }
  const absl::StatusOr<core::PreprocessedFrame> got = store_->Get({"scanner-a", 7});
  ASSERT_THAT(got, IsOk());
  ExpectSameFrame(*got, first);
  EXPECT_THAT(store_->List().value(), ElementsAre(SummaryIs("scanner-a", 7u, 1000)));
}

TEST_P(FrameStoreTest, GetOfAnUnknownKeyIsNotFound) {
  ASSERT_THAT(store_->Put(MakeStoredFrame("scanner-a", 7, 1000)), IsOk());
  EXPECT_THAT(store_->Get({"scanner-a", 8}), StatusIs(absl::StatusCode::kNotFound));
  EXPECT_THAT(store_->Get({"scanner-b", 7}), StatusIs(absl::StatusCode::kNotFound));
}

TEST_P(FrameStoreTest, InvalidFrameIsRefusedAndNotStored) {
  core::PreprocessedFrame frame = MakeStoredFrame("scanner-a", 7, 1000);
  frame.frame.range_counts.pop_back();
  EXPECT_THAT(store_->Put(frame),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("range_counts")));
  frame = MakeStoredFrame("scanner-a", 7, 1000);
  frame.quad_ok = cv::Mat1b::zeros(3, 3);
  EXPECT_THAT(store_->Put(frame),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("quad_ok")));
  EXPECT_THAT(store_->Get({"scanner-a", 7}), StatusIs(absl::StatusCode::kNotFound));
  EXPECT_TRUE(store_->List().value().empty());
}

TEST_P(FrameStoreTest, ListIsNewestFirstWithTiesByLargerFrameId) {
  ASSERT_THAT(store_->Put(MakeStoredFrame("a", 1, 300)), IsOk());
  ASSERT_THAT(store_->Put(MakeStoredFrame("a", 2, 100)), IsOk());
  ASSERT_THAT(store_->Put(MakeStoredFrame("b", 5, 200)), IsOk());
  ASSERT_THAT(store_->Put(MakeStoredFrame("b", 9, 200)), IsOk());
  ASSERT_THAT(store_->Put(MakeStoredFrame("a", 3, -50)), IsOk());
  EXPECT_THAT(store_->List().value(),
              ElementsAre(SummaryIs("a", 1u, 300), SummaryIs("b", 9u, 200), SummaryIs("b", 5u, 200),
                          SummaryIs("a", 2u, 100), SummaryIs("a", 3u, -50)));
}

TEST_P(FrameStoreTest, FrameIdsAndSourcesDoNotCollide) {
  // Sources that are prefixes of one another, and ids using all 8 bytes.
  const std::vector<std::pair<std::string, uint64_t>> keys = {
      {"a", 1}, {"ab", 1}, {"a", 256}, {"a", ~uint64_t{0}}, {"b", 0}};
  for (std::size_t i = 0; i < keys.size(); ++i) {
    ASSERT_THAT(store_->Put(MakeStoredFrame(keys[i].first, keys[i].second, static_cast<int64_t>(i),
                                            4, 4, /*seed=*/i)),
                IsOk());
  }
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const absl::StatusOr<core::PreprocessedFrame> got =
        store_->Get({keys[i].first, keys[i].second});
    ASSERT_THAT(got, IsOk());
    ExpectSameFrame(*got, MakeStoredFrame(keys[i].first, keys[i].second, static_cast<int64_t>(i), 4,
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
          const absl::StatusOr<PutResult> put = store_->Put(MakeStoredFrame(
              "s", id, static_cast<int64_t>(id) * 10, 8, 8, static_cast<uint32_t>(id)));
          if (!put.ok()) {
            ++failures[t];
          } else if (put->newly_stored) {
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
  const std::vector<FrameInfo> list = store_->List().value();
  ASSERT_EQ(list.size(), static_cast<std::size_t>(kThreads * kFramesPerThread));
  EXPECT_TRUE(std::is_sorted(list.begin(), list.end(), [](const auto& a, const auto& b) {
    return a.acquired_ns > b.acquired_ns;
  }));
  for (const FrameInfo& info : list) {
    EXPECT_THAT(store_->Get(info.key), IsOk());
  }
}

TEST_P(FrameStoreTest, ListHoldsEachFramesInfoWithItsRecordSize) {
  const core::PreprocessedFrame frame = MakeStoredFrame("scanner-a", 7, 1000);
  ASSERT_THAT(store_->Put(frame), IsOk());
  const std::vector<FrameInfo> list = store_->List().value();
  ASSERT_EQ(list.size(), 1u);
  const FrameInfo expected = InfoOf(frame);
  EXPECT_EQ(list[0].key, expected.key);
  EXPECT_EQ(list[0].sensor_in_world.matrix(), expected.sensor_in_world.matrix());
  EXPECT_EQ(list[0].points_min_world_m, expected.points_min_world_m);
  EXPECT_EQ(list[0].valid_pixels, expected.valid_pixels);
  EXPECT_GT(list[0].stored_bytes, 24u * 40u * 7u);  // counts, reflectance, metres, reasons
  EXPECT_EQ(store_->Usage().frames, 1u);
  EXPECT_EQ(store_->Usage().record_bytes, list[0].stored_bytes);
}

// Puts `count` frames one second apart, acquired and received (frame ids
// 0..count-1; `now_ns` is the store's clock), checking after each Put that
// the frames the policy keeps are all there and that what left the store is
// exactly what Put reported evicted.
void PutAndCheckRetention(FrameStore& store, int count, const RetentionPolicy& policy,
                          std::atomic<int64_t>& now_ns) {
  std::vector<FrameKey> evicted;
  uint64_t frame_bytes = 0;
  for (int i = 0; i < count; ++i) {
    now_ns += 1'000'000'000;
    const absl::StatusOr<PutResult> put =
        store.Put(MakeStoredFrame("s", i, int64_t{i} * 1'000'000'000, 24, 40, i));
    ASSERT_THAT(put, IsOk());
    ASSERT_TRUE(put->newly_stored);
    evicted.insert(evicted.end(), put->evicted.begin(), put->evicted.end());
    const std::vector<FrameInfo> list = store.List().value();
    frame_bytes = list.front().stored_bytes;
    // Newest first: the ids i, i-1, ... down to the oldest kept, none missing.
    for (std::size_t k = 0; k < list.size(); ++k) {
      ASSERT_EQ(list[k].key.frame_id, static_cast<uint64_t>(i) - k);
    }
    // Evicted: exactly the ids below the oldest kept, oldest first.
    ASSERT_EQ(evicted.size() + list.size(), static_cast<std::size_t>(i + 1));
    for (std::size_t k = 0; k < evicted.size(); ++k) ASSERT_EQ(evicted[k].frame_id, k);
    for (const FrameKey& key : put->evicted) {
      EXPECT_THAT(store.Get(key), StatusIs(absl::StatusCode::kNotFound));
    }
    // Within retention: every frame the policy keeps.
    const uint64_t kept = list.size();
    if (policy.max_frames > 0) {
      ASSERT_GE(kept, std::min<uint64_t>(policy.max_frames, i + 1));
    }
    if (policy.max_bytes > 0) {
      ASSERT_GE(kept * frame_bytes,
                std::min<uint64_t>(policy.max_bytes, (i + 1) * frame_bytes) - frame_bytes);
    }
    if (policy.max_age_ns > 0) {
      ASSERT_GE(static_cast<int64_t>(kept) * 1'000'000'000,
                std::min<int64_t>(policy.max_age_ns, int64_t{i} * 1'000'000'000));
    }
  }
  ASSERT_FALSE(evicted.empty()) << "the test should overrun the budget";
  // Reclaiming kept up: at most an eighth of the budget (one bucket) over.
  const uint64_t kept = store.Usage().frames;
  if (policy.max_frames > 0) {
    EXPECT_LE(kept, policy.max_frames + policy.max_frames / 8 + 1);
  }
  if (policy.max_bytes > 0) {
    EXPECT_LE(store.Usage().record_bytes,
              policy.max_bytes + policy.max_bytes / 8 + 2 * frame_bytes);
  }
  if (policy.max_age_ns > 0) {
    EXPECT_LE(static_cast<int64_t>(kept - 1) * 1'000'000'000,
              policy.max_age_ns + policy.max_age_ns / 8 + 1'000'000'000);
  }
}

TEST_P(FrameStoreTest, CountRetentionKeepsTheNewestFramesAndReportsTheRest) {
  const RetentionPolicy policy{.max_frames = 24};
  Reopen(policy);
  PutAndCheckRetention(*store_, 40, policy, now_ns_);
}

TEST_P(FrameStoreTest, ByteRetentionKeepsTheNewestFramesAndReportsTheRest) {
  const uint64_t frame_bytes = store_->Put(MakeStoredFrame("probe", 1, 0)).ok()
                                   ? store_->List().value().front().stored_bytes
                                   : 0;
  ASSERT_GT(frame_bytes, 0u);
  spec_ = NewSpec("bytes");
  const RetentionPolicy policy{.max_bytes = 24 * frame_bytes};
  Reopen(policy);
  PutAndCheckRetention(*store_, 40, policy, now_ns_);
}

TEST_P(FrameStoreTest, AgeRetentionKeepsTheNewestFramesAndReportsTheRest) {
  const RetentionPolicy policy{.max_age_ns = 24'000'000'000};
  Reopen(policy);
  PutAndCheckRetention(*store_, 40, policy, now_ns_);
}

TEST_P(FrameStoreTest, ConcurrentPutsWithRetentionLoseNothingAndReportEachEvictionOnce) {
  // Threads put interleaved acquisition times (so frames also land in
  // buckets already closed) while buckets open, close and are dropped. A
  // thread that falls behind may put a frame already outside retention:
  // refused OUT_OF_RANGE, and then neither stored nor reported evicted.
  const RetentionPolicy policy{.max_frames = 24};
  Reopen(policy);
  constexpr int kThreads = 4;
  constexpr int kFramesPerThread = 20;
  std::vector<std::vector<FrameKey>> evicted(kThreads);
  std::vector<std::vector<uint64_t>> refused(kThreads);
  std::vector<int> failures(kThreads, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < kFramesPerThread; ++i) {
        const int id = i * kThreads + t;
        const absl::StatusOr<PutResult> put = store_->Put(
            MakeStoredFrame("s", id, int64_t{id} * 1'000'000'000, 8, 8, static_cast<uint32_t>(id)));
        if (absl::IsOutOfRange(put.status())) {
          refused[t].push_back(id);
          continue;
        }
        if (!put.ok() || !put->newly_stored) {
          ++failures[t];
          continue;
        }
        evicted[t].insert(evicted[t].end(), put->evicted.begin(), put->evicted.end());
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  std::set<uint64_t> seen;
  for (int t = 0; t < kThreads; ++t) {
    EXPECT_EQ(failures[t], 0);
    for (const FrameKey& key : evicted[t]) {
      EXPECT_TRUE(seen.insert(key.frame_id).second) << "evicted twice: " << key.frame_id;
      EXPECT_THAT(store_->Get(key), StatusIs(absl::StatusCode::kNotFound));
    }
    for (const uint64_t id : refused[t]) {
      EXPECT_TRUE(seen.insert(id).second) << "refused and evicted: " << id;
      EXPECT_THAT(store_->Get({"s", id}), StatusIs(absl::StatusCode::kNotFound));
    }
  }
  const std::vector<FrameInfo> list = store_->List().value();
  for (const FrameInfo& info : list) {
    EXPECT_TRUE(seen.insert(info.key.frame_id).second)
        << "listed and evicted: " << info.key.frame_id;
    EXPECT_THAT(store_->Get(info.key), IsOk());
  }
  EXPECT_EQ(seen.size(), static_cast<std::size_t>(kThreads * kFramesPerThread));
  // The newest 24 are all kept.
  ASSERT_GE(list.size(), 24u);
  for (std::size_t k = 0; k < 24; ++k) {
    EXPECT_EQ(list[k].key.frame_id, static_cast<uint64_t>(kThreads * kFramesPerThread - 1 - k));
  }
  EXPECT_LT(list.size(), static_cast<std::size_t>(kThreads * kFramesPerThread));
}

// An ack means stored: a frame the policy would reclaim as soon as it were
// stored is refused, never answered "stored" and dropped.
void ExpectRefusedAsOutsideRetention(FrameStore& store, const core::PreprocessedFrame& late) {
  const StoreUsage before = store.Usage();
  const uint64_t newest_before = store.List().value().front().key.frame_id;
  EXPECT_THAT(store.Put(late),
              StatusIs(absl::StatusCode::kOutOfRange, HasSubstr("frame.acquired_ns")));
  EXPECT_THAT(store.Get({late.frame.source_id, late.frame.frame_id}),
              StatusIs(absl::StatusCode::kNotFound));
  EXPECT_EQ(store.Usage().frames, before.frames);
  EXPECT_EQ(store.List().value().front().key.frame_id, newest_before);
}

TEST_P(FrameStoreTest, AFrameOutsideCountRetentionIsRefusedNotAcked) {
  Reopen(RetentionPolicy{.max_frames = 4});
  for (int i = 10; i < 20; ++i) {
    ASSERT_THAT(store_->Put(MakeStoredFrame("s", i, int64_t{i} * 1000, 8, 8, i)), IsOk());
  }
  ExpectRefusedAsOutsideRetention(*store_, MakeStoredFrame("s", 1, 1000, 8, 8, 1));
}

TEST_P(FrameStoreTest, FramesAcquiredLongAgoButReceivedNowAreKeptUnderAgeRetention) {
  // A log replayed a year after it was recorded, into a store holding frames
  // acquired now: every frame was received within the hour.
  constexpr int64_t kYearNs = int64_t{365} * 24 * 3600 * 1'000'000'000;
  Reopen(RetentionPolicy{.max_age_ns = int64_t{3600} * 1'000'000'000});
  const int64_t now_ns = now_ns_.load();
  for (int i = 100; i < 110; ++i) {
    now_ns_ += 1'000'000'000;
    ASSERT_THAT(
        store_->Put(MakeStoredFrame("live", i, now_ns + int64_t{i} * 1'000'000'000, 8, 8, i)),
        IsOk());
  }
  for (int i = 0; i < 10; ++i) {
    now_ns_ += 1'000'000'000;
    const absl::StatusOr<PutResult> put = store_->Put(
        MakeStoredFrame("log", i, now_ns - kYearNs + int64_t{i} * 1'000'000'000, 8, 8, i));
    ASSERT_THAT(put, IsOk()) << i;
    EXPECT_TRUE(put->newly_stored);
    EXPECT_EQ(put->received_ns, now_ns_.load());
    EXPECT_TRUE(put->evicted.empty());
  }
  EXPECT_EQ(store_->Usage().frames, 20u);
  const std::vector<FrameInfo> list = store_->List().value();
  EXPECT_EQ(list.back().key.source_id, "log");  // oldest acquisition last
  EXPECT_EQ(list.back().received_ns, now_ns + 11 * int64_t{1'000'000'000});
  if (GetParam() != "memory") {
    // The receive times are stored: a reopened store ages by them too.
    Reopen(RetentionPolicy{.max_age_ns = int64_t{3600} * 1'000'000'000});
    EXPECT_EQ(store_->Usage().frames, 20u);
    EXPECT_EQ(store_->List().value().back().received_ns, list.back().received_ns);
  }
}

TEST_P(FrameStoreTest, FramesReceivedLongerAgoThanTheAgeAreReclaimedWhateverTheirAcquisition) {
  constexpr int64_t kHourNs = int64_t{3600} * 1'000'000'000;
  Reopen(RetentionPolicy{.max_age_ns = kHourNs});
  const int64_t start_ns = now_ns_.load();
  // The newest acquisitions, received two hours before the rest: by the
  // robot's clock they would be the ones kept.
  for (int i = 0; i < 5; ++i) {
    ASSERT_THAT(store_->Put(MakeStoredFrame("early", i, start_ns + 10 * kHourNs + i, 8, 8, i)),
                IsOk());
  }
  now_ns_ += 2 * kHourNs;
  std::vector<std::string> evicted;
  for (int i = 0; i < 5; ++i) {
    now_ns_ += 1'000'000'000;
    const absl::StatusOr<PutResult> put =
        store_->Put(MakeStoredFrame("late", i, start_ns + i, 8, 8, 10 + i));
    ASSERT_THAT(put, IsOk());
    EXPECT_TRUE(put->newly_stored);
    for (const FrameKey& key : put->evicted) evicted.push_back(key.source_id);
  }
  EXPECT_THAT(evicted, ElementsAre("early", "early", "early", "early", "early"));
  EXPECT_EQ(store_->Usage().frames, 5u);
  const std::vector<FrameInfo> kept = store_->List().value();
  for (const FrameInfo& info : kept) EXPECT_EQ(info.key.source_id, "late");
  for (int i = 0; i < 5; ++i) {
    EXPECT_THAT(store_->Get({"early", static_cast<uint64_t>(i)}),
                StatusIs(absl::StatusCode::kNotFound));
  }
}

TEST_P(FrameStoreTest, UnlimitedRetentionKeepsEverything) {
  for (int i = 0; i < 40; ++i) {
    const absl::StatusOr<PutResult> put = store_->Put(MakeStoredFrame("s", i, i, 8, 8, i));
    ASSERT_THAT(put, IsOk());
    EXPECT_TRUE(put->evicted.empty());
  }
  EXPECT_EQ(store_->Usage().frames, 40u);
}

INSTANTIATE_TEST_SUITE_P(BackEnds, FrameStoreTest,
                         ::testing::Values("memory", "rocksdb"
#ifdef LOCUS_HAVE_POSTGRES
                                           ,
                                           "postgres"
#endif
                                           ),
                         [](const auto& info) { return info.param; });

TEST(OpenFrameStoreTest, NegativeAgeIsInvalidArgumentNamingTheFlag) {
  EXPECT_THAT(OpenFrameStore("memory", {RetentionPolicy{.max_age_ns = -1}}),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--retain_hours")));
}

TEST(OpenFrameStoreTest, UnknownSpecIsInvalidArgumentNamingTheFlag) {
  for (const char* spec : {"", "redis:foo", "rocksdb:", "Memory", "rocksdb", "postgres:"}) {
    EXPECT_THAT(OpenFrameStore(spec),
                StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("--store")))
        << spec;
  }
}

}  // namespace
}  // namespace locus::storage
