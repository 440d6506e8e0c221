#include "server/internal/subimage_stream_reactor.h"

#include <utility>

#include "proto/conversions.h"
#include "server/internal/raw_messages.h"

namespace locus::server::internal {

SubimageStreamReactor::SubimageStreamReactor(ImageQueue* image_queue, WorkTracker* work)
    : image_queue_(image_queue), work_(work) {}

void SubimageStreamReactor::Start(std::vector<FrameSubimage> subimages) {
  subimages_ = std::move(subimages);
  next_ = 0;
  WriteNext();
}

void SubimageStreamReactor::Fail(grpc::Status status) { Finish(std::move(status)); }

void SubimageStreamReactor::WriteNext() {
  if (next_ >= subimages_.size()) {
    Finish(grpc::Status::OK);
    return;
  }
  const FrameSubimage& subimage = subimages_[next_];
  v1::Subimage message;
  proto::SubimageToProto(*subimage.frame, subimage.rect, &message);
  if (!SerializeRawMessage(message, &writing_)) {
    Finish(grpc::Status(grpc::StatusCode::INTERNAL,
                        "GetSubimages: a subimage could not be serialized"));
    return;
  }
  StartWrite(&writing_);
}

void SubimageStreamReactor::OnWriteDone(bool ok) {
  if (!ok) {
    // The client went away (or cancelled): nothing more can be written.
    Finish(grpc::Status(grpc::StatusCode::CANCELLED, "GetSubimages: the stream broke"));
    return;
  }
  FrameSubimage& written = subimages_[next_];
  image_queue_->stats().CountSubimages(
      1, BytesSavedBySubimage(written.frame->frame.scanner, written.rect));
  written.frame.reset();  // its pixels are no longer needed here
  ++next_;
  WriteNext();
}

void SubimageStreamReactor::OnDone() {
  work_->End();
  delete this;
}

}  // namespace locus::server::internal
