#include "server/calibration_service.h"

#include <utility>

#include "core/status_macros.h"

namespace locus::server {

absl::StatusOr<std::unique_ptr<CalibrationRegistry>> CalibrationRegistry::Open(
    storage::SourceStateStore* store) {
  LOCUS_ASSIGN_OR_RETURN(auto calibrations, store->LoadCalibrations());
  std::unique_ptr<CalibrationRegistry> registry(new CalibrationRegistry(store));
  absl::MutexLock lock(&registry->mutex_);
  registry->calibrations_ = std::move(calibrations);
  return registry;
}

std::optional<core::SensorCalibration> CalibrationRegistry::Get(
    const std::string& source_id) const {
  absl::MutexLock lock(&mutex_);
  const auto found = calibrations_.find(source_id);
  if (found == calibrations_.end()) return std::nullopt;
  return found->second;
}

absl::Status CalibrationRegistry::Set(const std::string& source_id,
                                      const core::SensorCalibration& calibration) {
  absl::MutexLock io_lock(&io_mutex_);
  LOCUS_RETURN_IF_ERROR(store_->SaveCalibration(source_id, calibration));
  absl::MutexLock lock(&mutex_);
  calibrations_[source_id] = calibration;
  return absl::OkStatus();
}

absl::Status CalibrationRegistry::Reload(const std::string& source_id) {
  absl::MutexLock io_lock(&io_mutex_);
  LOCUS_ASSIGN_OR_RETURN(std::optional<core::SensorCalibration> stored,
                         store_->LoadSourceCalibration(source_id));
  absl::MutexLock lock(&mutex_);
  if (stored) {
    calibrations_[source_id] = *stored;
  } else {
    calibrations_.erase(source_id);
  }
  return absl::OkStatus();
}

absl::Status CalibrationRegistry::ReloadAll() {
  absl::MutexLock io_lock(&io_mutex_);
  LOCUS_ASSIGN_OR_RETURN(auto stored, store_->LoadCalibrations());
  absl::MutexLock lock(&mutex_);
  calibrations_ = std::move(stored);
  return absl::OkStatus();
}

}  // namespace locus::server
