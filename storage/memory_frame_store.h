#ifndef LOCUS_STORAGE_MEMORY_FRAME_STORE_H_
#define LOCUS_STORAGE_MEMORY_FRAME_STORE_H_

#include <memory>

#include "storage/frame_store.h"
#include "storage/retention_policy.h"

namespace locus::storage {

// A thread-safe FrameStore that keeps encoded records in memory (tests,
// demos); "durable" means for the life of the object. It reclaims frame by
// frame, oldest first, once they are outside `retention`; `clock` stamps the
// receive times retention ages frames by (empty: absl::Now()).
std::unique_ptr<FrameStore> NewMemoryFrameStore(const RetentionPolicy& retention = {},
                                                ReceiveClock clock = {});

}  // namespace locus::storage

#endif  // LOCUS_STORAGE_MEMORY_FRAME_STORE_H_
