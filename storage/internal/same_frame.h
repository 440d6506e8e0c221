#ifndef LOCUS_STORAGE_INTERNAL_SAME_FRAME_H_
#define LOCUS_STORAGE_INTERNAL_SAME_FRAME_H_

#include "absl/status/status.h"
#include "core/range_frame.h"

namespace locus::storage::internal {

// OK when `sent` is the frame stored under its key, acquisition for
// acquisition: the same tags (time, scanner, conversion, robot state, poses,
// temperature) and the same raw range and reflectance samples, bit for bit
// (a bridge re-sending after a reconnect). Otherwise ALREADY_EXISTS naming
// the key and the first field that differs: another acquisition under a key
// already used.
absl::Status CheckSameFrame(const core::RangeFrame& stored, const core::RangeFrame& sent);

}  // namespace locus::storage::internal

#endif  // LOCUS_STORAGE_INTERNAL_SAME_FRAME_H_
