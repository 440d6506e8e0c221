#ifndef LOCUS_SERVER_SUBIMAGE_SELECTOR_H_
#define LOCUS_SERVER_SUBIMAGE_SELECTOR_H_

#include <cstddef>
#include <memory>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "server/footprint_index.h"
#include "server/subimage_query.h"
#include "storage/frame_info.h"

namespace locus::server {

// The subimage query's selection, geometry only (no pixel is read): it owns
// the footprint index of every frame the Image Queue Manager holds and
// answers which of them see a query's prism, with the rectangle of each
// image that does. The Image Queue Manager adds each stored frame and
// removes each reclaimed one; loading the selected frames' pixels is its
// part (ImageQueue::LoadSubimages). Thread-safe.
class SubimageSelector {
 public:
  void Add(std::shared_ptr<const FrameGeometry> frame);
  void Remove(const storage::FrameKey& key);

  // The frames that see the query's prism, newest first, each with the
  // rectangle of its image that does (not empty), at most query.max_images
  // of them. A frame is examined when its ground footprint meets the
  // prism's shadow (FootprintIndex) and kept when its rectangle
  // (core::SubimageRect) is not empty; frames_beyond_cap counts those left
  // past the cap. Without a band the selection's band is the one over the
  // frames under the polygon (BandOverFrames); none: no frames. The
  // frames' pixels are left null. The query must be valid
  // (core::ValidateRegionPrism when it has a band).
  SubimageSelection Select(const SubimageQuery& query) const;

  // Select's first step alone: the frames whose footprint meets the prism's
  // shadow, newest first, every one of them (no cap), and the band (the
  // query's, or BandOverFrames over them), without a rectangle. A map works
  // out the rectangles of the newest as it goes (SubimageRectOf) and stops
  // once it is settled, so that its cost does not grow with the frames
  // stored over its region. Cheap: bounding boxes and footprints only.
  SubimageCandidates Candidates(const SubimageQuery& query) const;

  // Frames indexed.
  std::size_t size() const;

 private:
  mutable absl::Mutex mutex_;
  FootprintIndex index_ ABSL_GUARDED_BY(mutex_);
};

}  // namespace locus::server

#endif  // LOCUS_SERVER_SUBIMAGE_SELECTOR_H_
