#ifndef LOCUS_SERVER_SOURCE_STATE_SYNC_H_
#define LOCUS_SERVER_SOURCE_STATE_SYNC_H_

// A replica's compensation and calibration kept in step with a store shared
// by replicas (PostgreSQL): each source whose state another replica changed
// is re-read from the store as its change feed says so, and every source
// after the feed was lost (notifications sent meanwhile are never
// delivered). Without it a replica would apply the correction it loaded at
// its start until restarted, and two replicas would answer different maps.

#include "server/calibration_service.h"
#include "server/compensation_service.h"
#include "server/image_queue.h"
#include "storage/frame_store.h"

namespace locus::server {

// Re-reads what `changes` names; a failure to read is logged (the state
// stays as it was until the next change or resync re-reads it).
void ApplySourceStateChanges(const storage::StoreChanges& changes,
                             CompensationRegistry& compensation, CalibrationRegistry& calibration);

// While it lives, the queue's store changes reach the registries. All three
// must outlive it.
class SourceStateSync {
 public:
  // Starts forwarding, then re-reads every source: a change the feed heard
  // between the registries' loading and now is not lost.
  SourceStateSync(ImageQueue* queue, CompensationRegistry* compensation,
                  CalibrationRegistry* calibration);
  // Stops forwarding, waiting for a re-read in progress.
  ~SourceStateSync();
  SourceStateSync(const SourceStateSync&) = delete;
  SourceStateSync& operator=(const SourceStateSync&) = delete;

 private:
  ImageQueue* const queue_;
};

}  // namespace locus::server

#endif  // LOCUS_SERVER_SOURCE_STATE_SYNC_H_
