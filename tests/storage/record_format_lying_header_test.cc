// A record whose frame info claims a larger image than its pixel data holds
// (a damaged or hostile store file with a valid checksum) is refused as
// DATA_LOSS before the decoder allocates the claimed image: the largest
// single allocation while decoding stays below the record's own size.
//
// The binary replaces the global operator new to see each allocation's size
// (std::vector's pixel buffers go through it), so it is a test of its own.

#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <new>
#include <random>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "storage/internal/record_format.h"
#include "tests/storage/stored_frames.h"
#include "tests/support/status_matchers.h"

namespace {

std::atomic<bool> g_watching{false};
std::atomic<std::size_t> g_largest{0};

void* Allocate(std::size_t size) {
  if (g_watching.load(std::memory_order_relaxed)) {
    std::size_t seen = g_largest.load(std::memory_order_relaxed);
    while (size > seen && !g_largest.compare_exchange_weak(seen, size)) {
    }
  }
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}

}  // namespace

void* operator new(std::size_t size) { return Allocate(size); }
void* operator new[](std::size_t size) { return Allocate(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace locus::storage::internal {
namespace {

using ::locus::testing::MakeStoredFrame;
using ::locus::testing::StatusIs;
using ::testing::HasSubstr;

constexpr char kSource[] = "s";

// `record` with its frame info's scanner rows and cols replaced and the
// checksum recomputed, so only the sizes lie.
std::string WithClaimedImage(std::string record, int32_t rows, int32_t cols) {
  // Payload: u32 info size, then the info: source_id (u32 length + bytes),
  // frame_id u64, acquired_ns i64, rows i32, cols i32.
  const std::size_t rows_at = kRecordHeaderBytes + 4 + 4 + (sizeof(kSource) - 1) + 8 + 8;
  std::memcpy(record.data() + rows_at, &rows, 4);
  std::memcpy(record.data() + rows_at + 4, &cols, 4);
  const uint32_t crc = Crc32c(std::string_view(record).substr(kRecordHeaderBytes));
  std::memcpy(record.data() + 8, &crc, 4);
  return record;
}

// The largest single operator-new allocation while decoding `record`.
std::size_t LargestAllocationDecoding(const std::string& record,
                                      absl::StatusOr<core::PreprocessedFrame>* decoded) {
  g_largest = 0;
  g_watching = true;
  *decoded = DecodeFrameRecord(record, {kSource, 1});
  g_watching = false;
  return g_largest.load();
}

TEST(RecordFormatLyingHeaderTest, TheTrueSizesDecode) {
  const std::string record = EncodeFrameRecord(MakeStoredFrame(kSource, 1, 2, 24, 40));
  // The header edit leaves a truthful record as it was.
  ASSERT_EQ(WithClaimedImage(record, 24, 40), record);
  absl::StatusOr<core::PreprocessedFrame> decoded;
  LargestAllocationDecoding(record, &decoded);
  EXPECT_TRUE(decoded.ok()) << decoded.status();
}

TEST(RecordFormatLyingHeaderTest, TheLargestImageClaimedIsRefusedWithoutAllocatingIt) {
  const std::string record = EncodeFrameRecord(MakeStoredFrame(kSource, 1, 2, 24, 40));
  const std::string lying = WithClaimedImage(record, core::kMaxImageSidePx, core::kMaxImageSidePx);
  absl::StatusOr<core::PreprocessedFrame> decoded;
  const std::size_t largest = LargestAllocationDecoding(lying, &decoded);
  EXPECT_THAT(decoded.status(),
              StatusIs(absl::StatusCode::kDataLoss, HasSubstr("pixel data of the wrong size")));
  // Believed, the claim would allocate 2 x 4096 x 4096 bytes of range counts.
  EXPECT_LT(largest, record.size())
      << "bytes allocated at once for a " << record.size() << "-byte record";
}

TEST(RecordFormatLyingHeaderTest, RandomClaimedSizesAreRefusedWithoutAllocatingThem) {
  const std::string record = EncodeFrameRecord(MakeStoredFrame(kSource, 1, 2, 24, 40));
  std::mt19937 random(20261224);
  std::uniform_int_distribution<int32_t> side(core::kMinImageSidePx, core::kMaxImageSidePx);
  for (int i = 0; i < 300; ++i) {
    const int32_t rows = side(random);
    const int32_t cols = side(random);
    if (rows == 24 && cols == 40) continue;
    absl::StatusOr<core::PreprocessedFrame> decoded;
    const std::size_t largest =
        LargestAllocationDecoding(WithClaimedImage(record, rows, cols), &decoded);
    EXPECT_THAT(decoded.status(), StatusIs(absl::StatusCode::kDataLoss)) << rows << " x " << cols;
    EXPECT_LT(largest, record.size()) << rows << " x " << cols;
  }
}

}  // namespace
}  // namespace locus::storage::internal
