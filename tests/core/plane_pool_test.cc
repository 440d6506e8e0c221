#include "core/plane_pool.h"

#include <cstdint>
#include <thread>
#include <vector>

#include "gtest/gtest.h"

namespace locus::core {
namespace {

constexpr std::size_t kPlaneBytes = 256 * 256 * sizeof(float);

TEST(PlanePool, AReleasedBufferServesTheNextPlaneOfItsSize) {
  PlanePool pool(4 * kPlaneBytes);
  cv::Mat1f first = AllocateMat<float>(256, 256, &pool);
  ASSERT_TRUE(pool.Holds(first));
  const uchar* const buffer = first.data;
  first.release();
  EXPECT_EQ(pool.usage().idle_bytes, kPlaneBytes);
  EXPECT_EQ(pool.usage().in_use_bytes, 0u);

  const cv::Mat1f second = AllocateMat<float>(256, 256, &pool);
  EXPECT_EQ(second.data, buffer);
  EXPECT_EQ(pool.usage().reused, 1u);
  EXPECT_EQ(pool.usage().mapped, 1u);
  EXPECT_EQ(pool.usage().in_use_bytes, kPlaneBytes);
  EXPECT_EQ(pool.usage().idle_bytes, 0u);
}

TEST(PlanePool, APlaneOfAnotherSizeTakesNoIdleBuffer) {
  PlanePool pool(4 * kPlaneBytes);
  AllocateMat<float>(256, 256, &pool).release();
  const cv::Mat1b smaller = AllocateMat<uint8_t>(256, 256, &pool);
  EXPECT_EQ(pool.usage().mapped, 2u);
  EXPECT_EQ(pool.usage().reused, 0u);
  EXPECT_EQ(pool.usage().idle_bytes, kPlaneBytes);
}

TEST(PlanePool, IdleBuffersBeyondTheCapAreReturnedToTheSystem) {
  PlanePool pool(2 * kPlaneBytes);
  std::vector<cv::Mat1f> planes;
  for (int i = 0; i < 5; ++i) planes.push_back(AllocateMat<float>(256, 256, &pool));
  EXPECT_EQ(pool.usage().in_use_bytes, 5 * kPlaneBytes);
  planes.clear();
  EXPECT_EQ(pool.usage().in_use_bytes, 0u);
  EXPECT_EQ(pool.usage().idle_bytes, 2 * kPlaneBytes);
}

TEST(PlanePool, ABufferLivesWhileAnyMatSharesIt) {
  PlanePool pool(4 * kPlaneBytes);
  cv::Mat1f owner = AllocateMat<float>(256, 256, &pool);
  owner.setTo(3.5f);
  const cv::Mat1f sharer = owner;
  const cv::Mat1f rows = owner.rowRange(10, 20);
  owner.release();
  EXPECT_EQ(pool.usage().in_use_bytes, kPlaneBytes);
  EXPECT_EQ(pool.usage().idle_bytes, 0u);
  EXPECT_EQ(sharer(255, 255), 3.5f);
  EXPECT_EQ(rows(0, 0), 3.5f);
}

TEST(PlanePool, ACloneOfAPooledPlaneIsOpenCvsOwn) {
  PlanePool pool(4 * kPlaneBytes);
  cv::Mat1f pooled = AllocateMat<float>(4, 4, &pool);
  pooled.setTo(1.0f);
  const cv::Mat1f cloned = pooled.clone();
  EXPECT_FALSE(pool.Holds(cloned));
  EXPECT_EQ(cloned(3, 3), 1.0f);
  EXPECT_EQ(pool.usage().mapped, 1u);
}

TEST(PlanePool, ThreadsTakingAndReleasingPlanesEachKeepTheirOwn) {
  PlanePool pool(8 * kPlaneBytes);
  constexpr int kThreads = 4;
  constexpr int kRounds = 200;
  std::vector<int> corrupted(kThreads, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&pool, &corrupted, t] {
      for (int round = 0; round < kRounds; ++round) {
        cv::Mat1f plane = AllocateMat<float>(256, 256, &pool);
        const float mark = static_cast<float>(t * kRounds + round);
        plane.setTo(mark);
        if (plane(0, 0) != mark || plane(255, 255) != mark) ++corrupted[t];
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  for (int t = 0; t < kThreads; ++t) EXPECT_EQ(corrupted[t], 0) << "thread " << t;
  const PlanePoolUsage usage = pool.usage();
  EXPECT_EQ(usage.in_use_bytes, 0u);
  EXPECT_EQ(usage.reused + usage.mapped, static_cast<uint64_t>(kThreads * kRounds));
  EXPECT_LE(usage.mapped, static_cast<uint64_t>(kThreads));
}

}  // namespace
}  // namespace locus::core
