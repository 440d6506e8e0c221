#ifndef LOCUS_SERVER_CALIBRATION_SERVICE_H_
#define LOCUS_SERVER_CALIBRATION_SERVICE_H_

// Each source's scanner-to-body calibration (paper, section 3), as
// locus-calibrate --apply sets it: kept in the store for the bridge to tag
// new frames with. Frames already stored keep the sensor_in_body they were
// tagged with, and maps use each frame's own.

#include <map>
#include <memory>
#include <optional>
#include <string>

#include "absl/base/thread_annotations.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "core/calibration_fit.h"
#include "storage/source_state_store.h"

namespace locus::server {

// Thread-safe; a calibration is stored before it is answered.
class CalibrationRegistry {
 public:
  // `store` must outlive the registry. The store's status when it cannot
  // load.
  static absl::StatusOr<std::unique_ptr<CalibrationRegistry>> Open(
      storage::SourceStateStore* store);

  std::optional<core::SensorCalibration> Get(const std::string& source_id) const;
  // The store's error when it cannot write (nothing changes then).
  absl::Status Set(const std::string& source_id, const core::SensorCalibration& calibration);

  // Takes the source's calibration as the store holds it now: another
  // replica over a shared store set it (storage::StoreChanges::
  // source_states). The store's error when it cannot read (nothing changes
  // then).
  absl::Status Reload(const std::string& source_id);
  // Every source's, after changes may have gone unheard (a resync).
  absl::Status ReloadAll();

 private:
  explicit CalibrationRegistry(storage::SourceStateStore* store) : store_(store) {}

  storage::SourceStateStore* const store_;
  // Held across the store's I/O, so that writes and re-reads reach the
  // store and the map in one order (a re-read never undoes a newer Set).
  absl::Mutex io_mutex_ ABSL_ACQUIRED_BEFORE(mutex_);
  // A leaf lock, never held across I/O: Get does not wait for the store
  // (a re-read may take the store's whole timeout, 15 s, when it is cut off).
  mutable absl::Mutex mutex_;
  std::map<std::string, core::SensorCalibration> calibrations_ ABSL_GUARDED_BY(mutex_);
};

}  // namespace locus::server

#endif  // LOCUS_SERVER_CALIBRATION_SERVICE_H_
