#include "server/subimage_selector.h"

#include <utility>
#include <vector>

namespace locus::server {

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

SubimageSelection SubimageSelector::Select(const SubimageQuery& query) const {
  SubimageSelection out;
  out.band = query.band;
  std::vector<std::shared_ptr<const FrameGeometry>> candidates;
  {
    absl::MutexLock lock(&mutex_);
    candidates = index_.FramesOver(
        RegionShadowWorld(query.polygon, query.region_in_world, query.band), query.source_id);
    if (!out.band) {
      out.band = BandOverFrames(candidates, query.region_in_world, query.band_margin_m);
      if (!out.band) return out;
      // A tilted region's shadow depends on the band.
      candidates = index_.FramesOver(
          RegionShadowWorld(query.polygon, query.region_in_world, out.band), query.source_id);
    }
  }
  // Rectangles from geometry alone, outside the lock.
  const core::RegionPrism prism{query.polygon, *out.band, query.region_in_world};
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (query.max_images > 0 && out.frames.size() >= static_cast<std::size_t>(query.max_images)) {
      out.frames_beyond_cap = static_cast<int>(candidates.size() - i);
      break;
    }
    const core::PixelRect rect = core::SubimageRect(
        candidates[i]->scanner, candidates[i]->sensor_in_world, prism, query.subimage);
    if (rect.empty()) continue;
    out.frames.push_back(FrameSubimage{std::move(candidates[i]), rect, nullptr});
  }
  return out;
}

}  // namespace locus::server
