#include "server/service_stats.h"

namespace locus::server {

void ServiceStats::CountAcquired() {
  absl::MutexLock lock(&mutex_);
  ++counters_.images_acquired;
}

void ServiceStats::CountStored() {
  absl::MutexLock lock(&mutex_);
  ++counters_.frames_stored;
}

void ServiceStats::CountRefused() {
  absl::MutexLock lock(&mutex_);
  ++counters_.frames_refused;
}

void ServiceStats::CountMapServed(const core::ElevationMap& map) {
  absl::MutexLock lock(&mutex_);
  ++counters_.maps_built;
  counters_.points_computed +=
      static_cast<uint64_t>(map.stats.cells_known + map.stats.cells_occluded);
}

void ServiceStats::CountSubimages(uint64_t subimages, uint64_t bytes_saved) {
  absl::MutexLock lock(&mutex_);
  counters_.subimages_transferred += subimages;
  counters_.bytes_saved_by_subimaging += bytes_saved;
}

ServiceCounters ServiceStats::counters() const {
  absl::MutexLock lock(&mutex_);
  return counters_;
}

}  // namespace locus::server
