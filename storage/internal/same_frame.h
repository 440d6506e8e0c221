#ifndef LOCUS_STORAGE_INTERNAL_SAME_FRAME_H_
#define LOCUS_STORAGE_INTERNAL_SAME_FRAME_H_

#include "absl/status/status.h"
#include "core/range_frame.h"
#include "storage/frame_info.h"

namespace locus::storage::internal {

// OK when `sent` is the frame stored under its key, acquisition for
// acquisition: the same tags (time, scanner, conversion, robot state, poses,
// temperature) and the same raw range and reflectance samples, bit for bit
// (a bridge re-sending after a reconnect). Otherwise ALREADY_EXISTS naming
// the key and the first field that differs: another acquisition under a key
// already used.
absl::Status CheckSameFrame(const core::RangeFrame& stored, const core::RangeFrame& sent);

// The same check against a frame known only by its index entry (its record
// damaged): the same tags, and the same valid pixel count and world bounding
// box, which preprocessing derives from the samples (the samples themselves
// are only in the record). ALREADY_EXISTS as above otherwise.
absl::Status CheckSameIndexedFrame(const FrameInfo& indexed, const FrameInfo& sent);

}  // namespace locus::storage::internal

#endif  // LOCUS_STORAGE_INTERNAL_SAME_FRAME_H_
