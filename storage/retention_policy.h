#ifndef LOCUS_STORAGE_RETENTION_POLICY_H_
#define LOCUS_STORAGE_RETENTION_POLICY_H_

#include <cstdint>
#include <functional>
#include <string_view>

#include "absl/status/status.h"

namespace locus::storage {

// How much a store keeps: the newest frames within every limit set (0 = no
// limit). The frame received last is always kept. A frame is outside
// retention once the frames acquired after it fill a byte or count limit,
// or when it was received more than max_age_ns before the newest frame the
// store received (the server's clock, not the robot's: a frame acquired
// long ago, from a replayed log or a robot whose clock is behind, is kept as
// long as one acquired now; and a store left idle keeps what it has).
// Stores reclaim in groups (the RocksDB store's time buckets) and reclaim a
// group only when all of it is outside retention, so nothing within
// retention is ever lost and a budget is exceeded by at most about one
// group.
struct RetentionPolicy {
  uint64_t max_bytes = 0;  // record bytes (FrameInfo::stored_bytes)
  uint64_t max_frames = 0;
  int64_t max_age_ns = 0;

  bool unlimited() const { return max_bytes == 0 && max_frames == 0 && max_age_ns == 0; }
};

// INVALID_ARGUMENT naming the flag (--retain_hours) for a negative age.
absl::Status ValidateRetentionPolicy(const RetentionPolicy& policy);

// True when a group of frames with `newer_frames` frames of `newer_bytes`
// record bytes acquired after all of it lies outside the count or byte
// limit.
bool OutsideSizeRetention(const RetentionPolicy& policy, uint64_t newer_frames,
                          uint64_t newer_bytes);

// True when a group of frames, the last of them received at
// `group_newest_received_ns`, lies outside the age limit; `newest_received_ns`
// is the newest receive time in the store.
bool OutsideAgeRetention(const RetentionPolicy& policy, int64_t group_newest_received_ns,
                         int64_t newest_received_ns);

// The server's clock (ns since the Unix epoch) by which a store stamps the
// frames it takes; empty: absl::Now(). Tests pass their own.
using ReceiveClock = std::function<int64_t()>;
int64_t ReceivedNow(const ReceiveClock& clock);

// OUT_OF_RANGE naming frame.acquired_ns for the frame `key` ("source/id"),
// which retention would reclaim as soon as it were stored: it is refused, so
// that an OK answer always means stored.
absl::Status ReclaimedAtOnceError(std::string_view key, int64_t acquired_ns);

// The most one time bucket of the RocksDB store may hold before a newer
// frame opens the next: an eighth of each limit set (so reclaiming whole
// buckets overshoots a budget by at most an eighth), and at most 256 MiB and
// one hour of acquisitions.
struct BucketLimits {
  uint64_t max_bytes = 0;
  uint64_t max_frames = 0;
  int64_t max_span_ns = 0;
};
BucketLimits BucketLimitsFor(const RetentionPolicy& policy);

}  // namespace locus::storage

#endif  // LOCUS_STORAGE_RETENTION_POLICY_H_
