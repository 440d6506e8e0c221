#ifndef LOCUS_TESTS_SERVER_IMAGE_QUEUE_READS_H_
#define LOCUS_TESTS_SERVER_IMAGE_QUEUE_READS_H_

// Reads of an ImageQueue the tests make in one call: the frames in order,
// and the subimage query with its pixels.

#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/polygon.h"
#include "core/preprocessed_frame.h"
#include "server/image_queue.h"
#include "server/subimage_query.h"

namespace locus::server::testing {

// The frames of `source_id` (every source when empty), newest first, at most
// `max_frames` (0: all), their pixels loaded; one that cannot be read is
// left out.
inline std::vector<std::shared_ptr<const core::PreprocessedFrame>> LoadedFrames(
    const ImageQueue& queue, std::string_view source_id = {}, int max_frames = 0) {
  std::vector<std::shared_ptr<const core::PreprocessedFrame>> frames;
  for (const FrameInfo& info : queue.Infos(source_id, max_frames)) {
    if (auto frame = queue.Load(info.key); frame.ok()) frames.push_back(*std::move(frame));
  }
  return frames;
}

// The subimage query, selected then loaded.
inline SubimageSelection FramesSeeing(const ImageQueue& queue, const SubimageQuery& query) {
  SubimageSelection selection = queue.SelectSubimages(query);
  selection.frames = queue.LoadSubimages(std::move(selection.frames));
  return selection;
}

// The same for a world-frame prism.
inline std::vector<FrameSubimage> FramesSeeing(const ImageQueue& queue,
                                               const core::Polygon2& polygon_world,
                                               const core::ElevationBand& band,
                                               std::string_view source_id, int max_images) {
  SubimageQuery query;
  query.polygon = polygon_world;
  query.band = band;
  query.source_id = std::string(source_id);
  query.max_images = max_images;
  return FramesSeeing(queue, query).frames;
}

}  // namespace locus::server::testing

#endif  // LOCUS_TESTS_SERVER_IMAGE_QUEUE_READS_H_
