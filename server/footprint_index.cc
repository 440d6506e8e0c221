#include "server/footprint_index.h"

#include <algorithm>
#include <cmath>

#include "absl/container/flat_hash_set.h"

namespace locus::server {
namespace {

// Bucket coordinates beyond this (in buckets) would overflow int64 maths:
// such frames live on the oversized list.
constexpr double kMaxBucketCoordinate = 1e15;

void EraseValue(std::vector<std::shared_ptr<const FrameGeometry>>* list,
                const FrameGeometry* value) {
  std::erase_if(*list, [value](const auto& frame) { return frame.get() == value; });
}

// Newest acquisition first; ties: larger frame_id, then source_id.
bool NewerThan(const FrameGeometry& a, const FrameGeometry& b) {
  if (a.acquired_ns != b.acquired_ns) return a.acquired_ns > b.acquired_ns;
  if (a.key.frame_id != b.key.frame_id) return a.key.frame_id > b.key.frame_id;
  return a.key.source_id < b.key.source_id;
}

FrameGeometry GeometryWithoutFootprint(const storage::FrameInfo& info) {
  FrameGeometry out;
  out.key = info.key;
  out.acquired_ns = info.acquired_ns;
  out.scanner = info.scanner;
  out.sensor_in_world = info.sensor_in_world;
  out.points_min_world_m = info.points_min_world_m;
  out.points_max_world_m = info.points_max_world_m;
  return out;
}

}  // namespace

FrameGeometry GeometryOf(const core::PreprocessedFrame& frame) {
  FrameGeometry out = GeometryWithoutFootprint(storage::InfoOf(frame));
  out.footprint = core::ComputeGroundFootprint(frame);
  return out;
}

FrameGeometry GeometryOf(const storage::FrameInfo& info) {
  FrameGeometry out = GeometryWithoutFootprint(info);
  if (info.valid_pixels == 0) return out;
  const Eigen::Vector3d& lo = info.points_min_world_m;
  const Eigen::Vector3d& hi = info.points_max_world_m;
  out.footprint = core::FootprintOfPoints({info.sensor_in_world.translation().head<2>(),
                                           {lo.x(), lo.y()},
                                           {hi.x(), lo.y()},
                                           {hi.x(), hi.y()},
                                           {lo.x(), hi.y()}});
  return out;
}

FootprintIndex::FootprintIndex(double bucket_m)
    : bucket_m_(std::isfinite(bucket_m) && bucket_m > 0.0 ? bucket_m : 2.0) {}

FootprintIndex::BucketRange FootprintIndex::RangeOf(const Eigen::Vector2d& min_xy,
                                                    const Eigen::Vector2d& max_xy) const {
  BucketRange range;
  const Eigen::Vector2d lo = (min_xy / bucket_m_).array().floor();
  const Eigen::Vector2d hi = (max_xy / bucket_m_).array().floor();
  if (!lo.allFinite() || !hi.allFinite() || lo.cwiseAbs().maxCoeff() > kMaxBucketCoordinate ||
      hi.cwiseAbs().maxCoeff() > kMaxBucketCoordinate) {
    range.oversized = true;
    return range;
  }
  range.x0 = static_cast<int64_t>(lo.x());
  range.y0 = static_cast<int64_t>(lo.y());
  range.x1 = static_cast<int64_t>(hi.x());
  range.y1 = static_cast<int64_t>(hi.y());
  const double count = (hi.x() - lo.x() + 1.0) * (hi.y() - lo.y() + 1.0);
  range.oversized = count > static_cast<double>(kMaxBucketsPerEntry);
  return range;
}

void FootprintIndex::Insert(std::shared_ptr<const FrameGeometry> frame) {
  Remove(frame->key);
  Key key{frame->key.source_id, frame->key.frame_id};
  if (frame->footprint.empty()) {
    // Sees nothing: kept so that Remove and size() stay consistent, but in
    // no bucket.
    entries_[std::move(key)] = Entry{std::move(frame), BucketRange{}};
    return;
  }
  Entry entry{frame, RangeOf(frame->footprint.min_xy_m, frame->footprint.max_xy_m)};
  if (entry.buckets.oversized) {
    oversized_.push_back(frame);
  } else {
    for (int64_t x = entry.buckets.x0; x <= entry.buckets.x1; ++x) {
      for (int64_t y = entry.buckets.y0; y <= entry.buckets.y1; ++y) {
        buckets_[Bucket{x, y}].push_back(frame);
      }
    }
  }
  entries_[std::move(key)] = std::move(entry);
}

void FootprintIndex::Unlink(const Entry& entry) {
  const FrameGeometry* frame = entry.frame.get();
  if (entry.buckets.oversized) {
    EraseValue(&oversized_, frame);
    return;
  }
  for (int64_t x = entry.buckets.x0; x <= entry.buckets.x1; ++x) {
    for (int64_t y = entry.buckets.y0; y <= entry.buckets.y1; ++y) {
      auto it = buckets_.find(Bucket{x, y});
      if (it == buckets_.end()) continue;
      EraseValue(&it->second, frame);
      if (it->second.empty()) buckets_.erase(it);
    }
  }
}

bool FootprintIndex::Remove(const storage::FrameKey& key) {
  auto it = entries_.find(Key{key.source_id, key.frame_id});
  if (it == entries_.end()) return false;
  Unlink(it->second);
  entries_.erase(it);
  return true;
}

std::vector<std::shared_ptr<const FrameGeometry>> FootprintIndex::FramesOver(
    const core::Polygon2& polygon_world, std::string_view source_id) const {
  std::vector<std::shared_ptr<const FrameGeometry>> out;
  if (polygon_world.vertices_m.empty()) return out;
  const auto [lo, hi] = core::PolygonBounds(polygon_world);
  const BucketRange range = RangeOf(lo, hi);

  // Each frame once (a footprint spans several buckets), by its shared
  // pointer in the index: no lookup by key for the answer.
  absl::flat_hash_set<const FrameGeometry*> seen;
  std::vector<const std::shared_ptr<const FrameGeometry>*> candidates;
  const auto consider = [&](const std::shared_ptr<const FrameGeometry>& frame) {
    if (seen.insert(frame.get()).second) candidates.push_back(&frame);
  };
  if (range.oversized || range.count() > static_cast<int64_t>(entries_.size())) {
    // Visiting the buckets would cost more than looking at every frame.
    for (const auto& [key, entry] : entries_) consider(entry.frame);
  } else {
    for (int64_t x = range.x0; x <= range.x1; ++x) {
      for (int64_t y = range.y0; y <= range.y1; ++y) {
        auto it = buckets_.find(Bucket{x, y});
        if (it == buckets_.end()) continue;
        for (const auto& frame : it->second) consider(frame);
      }
    }
    for (const auto& frame : oversized_) consider(frame);
  }

  std::vector<const std::shared_ptr<const FrameGeometry>*> hits;
  for (const std::shared_ptr<const FrameGeometry>* frame : candidates) {
    if (!source_id.empty() && (*frame)->key.source_id != source_id) continue;
    if (!core::FootprintMeetsPolygon((*frame)->footprint, polygon_world)) continue;
    hits.push_back(frame);
  }
  std::sort(hits.begin(), hits.end(),
            [](const auto* a, const auto* b) { return NewerThan(**a, **b); });
  out.reserve(hits.size());
  for (const std::shared_ptr<const FrameGeometry>* frame : hits) out.push_back(*frame);
  return out;
}

}  // namespace locus::server
