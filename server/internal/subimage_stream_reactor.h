#ifndef LOCUS_SERVER_INTERNAL_SUBIMAGE_STREAM_REACTOR_H_
#define LOCUS_SERVER_INTERNAL_SUBIMAGE_STREAM_REACTOR_H_

#include <cstddef>
#include <vector>

#include "grpcpp/grpcpp.h"
#include "locus/v1/elevation_map.pb.h"
#include "server/image_queue.h"
#include "server/internal/work_tracker.h"

namespace locus::server::internal {

// One GetSubimages call. The subimages are selected on the gRPC thread
// (geometry only) and loaded by a map worker, which hands them to Start;
// they are then written one at a time, newest first, each encoded and
// serialized (the method is raw: see raw_messages.h) just before its write,
// so one message is in memory at a time. Each subimage
// written is counted (ServiceStats::CountSubimages, with the bytes it saved).
//
// Holds one unit of `work` (begun by the caller) until OnDone. Lifetime:
// gRPC owns the reactor until OnDone deletes it; exactly one of Start and
// Fail is called, once, and only one write is ever in flight, so no lock
// is needed.
class SubimageStreamReactor final : public grpc::ServerWriteReactor<grpc::ByteBuffer> {
 public:
  SubimageStreamReactor(ImageQueue* image_queue, WorkTracker* work);

  // Streams `subimages` (loaded), then finishes OK.
  void Start(std::vector<FrameSubimage> subimages);
  // Finishes with `status` and no message.
  void Fail(grpc::Status status);

  void OnWriteDone(bool ok) override;
  void OnDone() override;

 private:
  ~SubimageStreamReactor() override = default;
  void WriteNext();

  ImageQueue* const image_queue_;
  WorkTracker* const work_;
  std::vector<FrameSubimage> subimages_;
  std::size_t next_ = 0;      // the subimage being written
  grpc::ByteBuffer writing_;  // the subimage being written, serialized
};

}  // namespace locus::server::internal

#endif  // LOCUS_SERVER_INTERNAL_SUBIMAGE_STREAM_REACTOR_H_
