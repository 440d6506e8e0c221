// libFuzzer target: bytes as a locus.v1.Frame, down the server's ingest path.
// Parse -> proto::FrameFromProto (decoding and validation) -> ImageQueue::
// Ingest (clock check, core::PreprocessFrame, the store's record encoding)
// -> ImageQueue::Load (the record decoded again): what StreamFrames does to
// each message, less gRPC. A frame the conversion accepts must be stored
// or refused with a status; one stored must read back under its key.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "google/protobuf/stubs/logging.h"
#include "locus/v1/frame.pb.h"
#include "proto/conversions.h"
#include "server/image_queue.h"
#include "storage/memory_frame_store.h"

// Protobuf logs every string field that is not UTF-8: noise, thousands a run.
extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  google::protobuf::SetLogHandler(nullptr);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  locus::v1::Frame message;
  if (!message.ParseFromArray(data, static_cast<int>(size))) return 0;
  absl::StatusOr<locus::core::RangeFrame> frame = locus::proto::FrameFromProto(message);
  if (!frame.ok()) return 0;
  const locus::storage::FrameKey key{frame->source_id, frame->frame_id};

  // A queue of its own for each input (no cache: Load decodes the record),
  // so one input cannot change what the next one meets.
  absl::StatusOr<std::unique_ptr<locus::server::ImageQueue>> queue =
      locus::server::ImageQueue::Create(locus::storage::NewMemoryFrameStore(), {},
                                        /*cache_bytes=*/0);
  if (!queue.ok()) std::abort();
  absl::StatusOr<bool> stored = (*queue)->Ingest(*std::move(frame));
  if (!stored.ok()) return 0;
  absl::StatusOr<std::shared_ptr<const locus::core::PreprocessedFrame>> loaded =
      (*queue)->Load(key);
  if (!loaded.ok()) {
    std::fprintf(stderr, "a stored frame does not read back: %s\n",
                 loaded.status().ToString().c_str());
    std::abort();
  }
  return 0;
}
