#include "storage/retention_policy.h"

#include <algorithm>
#include <limits>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"

namespace locus::storage {
namespace {

constexpr uint64_t kMaxBucketBytes = uint64_t{256} << 20;
constexpr int64_t kMaxBucketSpanNs = int64_t{3600} * 1'000'000'000;
// A group of eight buckets per budget: whole-bucket reclaiming overshoots by
// at most one of them.
constexpr uint64_t kBucketsPerBudget = 8;

}  // namespace

absl::Status ValidateRetentionPolicy(const RetentionPolicy& policy) {
  if (policy.max_age_ns < 0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--retain_hours: must be >= 0 (0 = no limit), got ", policy.max_age_ns, " ns"));
  }
  return absl::OkStatus();
}

bool OutsideSizeRetention(const RetentionPolicy& policy, uint64_t newer_frames,
                          uint64_t newer_bytes) {
  if (policy.max_frames > 0 && newer_frames >= policy.max_frames) return true;
  if (policy.max_bytes > 0 && newer_frames > 0 && newer_bytes >= policy.max_bytes) return true;
  return false;
}

bool OutsideAgeRetention(const RetentionPolicy& policy, int64_t group_newest_received_ns,
                         int64_t newest_received_ns) {
  return policy.max_age_ns > 0 && newest_received_ns - group_newest_received_ns > policy.max_age_ns;
}

int64_t ReceivedNow(const ReceiveClock& clock) {
  return clock ? clock() : absl::ToUnixNanos(absl::Now());
}

absl::Status ReclaimedAtOnceError(std::string_view key, int64_t acquired_ns) {
  return absl::OutOfRangeError(absl::StrCat(
      "frame.acquired_ns: frame ", absl::string_view(key.data(), key.size()), " acquired at ",
      acquired_ns,
      " ns is older than every frame the store keeps, and the newer ones fill its retention "
      "(--retain_mb, --retain_frames): it would be reclaimed at once, so it is not stored"));
}

BucketLimits BucketLimitsFor(const RetentionPolicy& policy) {
  BucketLimits limits;
  limits.max_bytes =
      policy.max_bytes > 0
          ? std::clamp<uint64_t>(policy.max_bytes / kBucketsPerBudget, 1, kMaxBucketBytes)
          : kMaxBucketBytes;
  limits.max_frames = policy.max_frames > 0
                          ? std::max<uint64_t>(policy.max_frames / kBucketsPerBudget, 1)
                          : std::numeric_limits<uint64_t>::max();
  limits.max_span_ns =
      policy.max_age_ns > 0
          ? std::clamp<int64_t>(policy.max_age_ns / static_cast<int64_t>(kBucketsPerBudget), 1,
                                kMaxBucketSpanNs)
          : kMaxBucketSpanNs;
  return limits;
}

}  // namespace locus::storage
