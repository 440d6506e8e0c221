#ifndef LOCUS_STORAGE_MEMORY_FRAME_STORE_H_
#define LOCUS_STORAGE_MEMORY_FRAME_STORE_H_

#include <memory>

#include "storage/frame_store.h"

namespace locus::storage {

// A thread-safe FrameStore that keeps frames in memory (tests, demos). "Durable"
// means for the life of the object.
std::unique_ptr<FrameStore> NewMemoryFrameStore();

}  // namespace locus::storage

#endif  // LOCUS_STORAGE_MEMORY_FRAME_STORE_H_
