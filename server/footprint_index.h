#ifndef LOCUS_SERVER_FOOTPRINT_INDEX_H_
#define LOCUS_SERVER_FOOTPRINT_INDEX_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "Eigen/Core"
#include "absl/container/flat_hash_map.h"
#include "core/ground_footprint.h"
#include "core/pose.h"
#include "core/preprocessed_frame.h"
#include "core/scanner_model.h"
#include "storage/frame_info.h"

namespace locus::server {

// What the index keeps of a stored frame: the geometry that decides
// whether it sees a region and where in its image, without its pixels.
struct FrameGeometry {
  storage::FrameKey key;
  int64_t acquired_ns = 0;
  core::ScannerModel scanner;
  core::Pose3 sensor_in_world = core::Pose3::Identity();
  core::GroundFootprint footprint;
  // World bounding box of the valid points (min > max when none): the
  // default elevation band of a map over the frame.
  Eigen::Vector3d points_min_world_m = Eigen::Vector3d::Constant(1.0);
  Eigen::Vector3d points_max_world_m = Eigen::Vector3d::Constant(-1.0);
};

// The geometry of a preprocessed frame, with its exact footprint
// (core::ComputeGroundFootprint reads every valid pixel once: about 0.3 ms
// for 256 x 256).
FrameGeometry GeometryOf(const core::PreprocessedFrame& frame);

// The geometry of a frame known by its metadata only, with a coarser
// footprint that needs no pixel: the polytope around the sensor origin and
// the corners of the valid points' bounding box, which holds every measured
// ray too.
FrameGeometry GeometryOf(const storage::FrameInfo& info);

// A spatial index over frames' ground footprints (world x-y): a uniform
// grid of square buckets, each listing the frames whose footprint's
// bounding box overlaps it. A query visits the buckets under the region's
// bounding box and keeps the frames whose footprint meets the region
// exactly (core::FootprintMeetsPolygon). Footprints or queries spanning
// more than kMaxBucketsPerEntry buckets skip the grid (a linear scan).
//
// Not thread-safe: the ImageQueue guards it with its lock.
class FootprintIndex {
 public:
  static constexpr int64_t kMaxBucketsPerEntry = 4096;

  // `bucket_m`: the grid's bucket edge (metres, > 0); about a footprint's
  // width divided by 4 keeps both lists and queries short.
  explicit FootprintIndex(double bucket_m = 2.0);

  FootprintIndex(const FootprintIndex&) = delete;
  FootprintIndex& operator=(const FootprintIndex&) = delete;

  // Adds a frame; one with the same key is replaced.
  void Insert(std::shared_ptr<const FrameGeometry> frame);
  // Drops a frame (evicted); false when it was not indexed.
  bool Remove(const storage::FrameKey& key);

  // Frames of `source_id` (every source when empty) whose footprint meets
  // `polygon_world` (world x-y, any simple polygon), newest acquisition
  // first (ties: larger frame_id, then source_id).
  std::vector<std::shared_ptr<const FrameGeometry>> FramesOver(const core::Polygon2& polygon_world,
                                                               std::string_view source_id) const;

  std::size_t size() const { return entries_.size(); }

 private:
  // Bucket coordinates of a world x-y range, inclusive.
  struct BucketRange {
    int64_t x0 = 0, y0 = 0, x1 = -1, y1 = -1;
    bool oversized = false;  // too many buckets (or too far out) for the grid
    int64_t count() const { return (x1 - x0 + 1) * (y1 - y0 + 1); }
  };
  struct Entry {
    std::shared_ptr<const FrameGeometry> frame;
    BucketRange buckets;
  };
  using Key = std::pair<std::string, uint64_t>;
  using Bucket = std::pair<int64_t, int64_t>;

  BucketRange RangeOf(const Eigen::Vector2d& min_xy, const Eigen::Vector2d& max_xy) const;
  void Unlink(const Entry& entry);

  const double bucket_m_;
  absl::flat_hash_map<Key, Entry> entries_;
  absl::flat_hash_map<Bucket, std::vector<std::shared_ptr<const FrameGeometry>>> buckets_;
  std::vector<std::shared_ptr<const FrameGeometry>> oversized_;
};

}  // namespace locus::server

#endif  // LOCUS_SERVER_FOOTPRINT_INDEX_H_
