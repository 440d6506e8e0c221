#include "server/subimage_selector.h"

#include <cstddef>
#include <utility>
#include <vector>

namespace locus::server {
namespace {

bool SameVertices(const core::Polygon2& a, const core::Polygon2& b) {
  if (a.vertices_m.size() != b.vertices_m.size()) return false;
  for (std::size_t i = 0; i < a.vertices_m.size(); ++i) {
    if (a.vertices_m[i] != b.vertices_m[i]) return false;
  }
  return true;
}

}  // namespace

void SubimageSelector::Add(std::shared_ptr<const FrameGeometry> frame) {
  absl::MutexLock lock(&mutex_);
  index_.Insert(std::move(frame));
}

void SubimageSelector::Remove(const storage::FrameKey& key) {
  absl::MutexLock lock(&mutex_);
  index_.Remove(key);
}

std::size_t SubimageSelector::size() const {
  absl::MutexLock lock(&mutex_);
  return index_.size();
}

SubimageCandidates SubimageSelector::Candidates(const SubimageQuery& query) const {
  SubimageCandidates out;
  out.band = query.band;
  const core::Polygon2 shadow = RegionShadowWorld(query.polygon, query.region_in_world, query.band);
  absl::MutexLock lock(&mutex_);
  out.frames = index_.FramesOver(shadow, query.source_id);
  if (!out.band) {
    out.band = BandOverFrames(out.frames, query.region_in_world, query.band_margin_m);
    if (!out.band) {
      out.frames.clear();
      return out;
    }
    // A tilted region's shadow depends on the band; a level one's does not,
    // and the frames under it are those already found.
    const core::Polygon2 banded = RegionShadowWorld(query.polygon, query.region_in_world, out.band);
    if (!SameVertices(banded, shadow)) out.frames = index_.FramesOver(banded, query.source_id);
  }
  return out;
}

SubimageSelection SubimageSelector::Select(const SubimageQuery& query) const {
  SubimageCandidates candidates = Candidates(query);
  SubimageSelection out;
  out.band = candidates.band;
  if (!out.band) return out;
  // Rectangles from geometry alone, outside the lock.
  const core::RegionPrism prism{query.polygon, *out.band, query.region_in_world};
  for (std::size_t i = 0; i < candidates.frames.size(); ++i) {
    if (query.max_images > 0 && out.frames.size() >= static_cast<std::size_t>(query.max_images)) {
      out.frames_beyond_cap = static_cast<int>(candidates.frames.size() - i);
      break;
    }
    const core::PixelRect rect = SubimageRectOf(*candidates.frames[i], prism, query.subimage);
    if (rect.empty()) continue;
    out.frames.push_back(FrameSubimage{std::move(candidates.frames[i]), rect, nullptr});
  }
  return out;
}

}  // namespace locus::server
