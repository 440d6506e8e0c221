#ifndef LOCUS_SERVER_SERVICE_STATS_H_
#define LOCUS_SERVER_SERVICE_STATS_H_

#include <cstdint>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "core/elevation_map.h"

namespace locus::server {

// Counters behind GetStats (the paper's Table 1). Monotonic since start-up.
struct ServiceCounters {
  uint64_t images_acquired = 0;  // frames received on StreamFrames (good, bad, duplicate)
  uint64_t frames_stored = 0;    // frames newly stored by this process
  uint64_t frames_refused = 0;   // frames refused (not stored): invalid or not storable
  uint64_t maps_built = 0;       // elevation maps served
  uint64_t points_computed = 0;  // KNOWN + OCCLUDED cells over every map served
  // Subimages handed out: streamed by GetSubimages, or given to a map built
  // in-process (the paper's LTM asks the IQM for them too).
  uint64_t subimages_transferred = 0;
  // For each of those, the whole image's bytes minus the subimage's
  // (kSubimageBytesPerPixel per pixel).
  uint64_t bytes_saved_by_subimaging = 0;
};

// The service's statistics: the Image Queue Manager counts what it stores
// and refuses, the handlers what they receive and serve. Thread-safe; a
// snapshot (counters()) is consistent across its fields.
class ServiceStats {
 public:
  void CountAcquired();
  void CountStored();
  void CountRefused();
  // A map served: one map, its KNOWN and OCCLUDED cells as points computed.
  void CountMapServed(const core::ElevationMap& map);
  // `subimages` handed out that saved `bytes_saved` in all.
  void CountSubimages(uint64_t subimages, uint64_t bytes_saved);

  ServiceCounters counters() const;

 private:
  mutable absl::Mutex mutex_;
  ServiceCounters counters_ ABSL_GUARDED_BY(mutex_);
};

}  // namespace locus::server

#endif  // LOCUS_SERVER_SERVICE_STATS_H_
