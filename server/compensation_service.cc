#include "server/compensation_service.h"

#include <optional>
#include <utility>

#include "core/status_macros.h"

namespace locus::server {

absl::StatusOr<std::unique_ptr<CompensationRegistry>> CompensationRegistry::Open(
    storage::SourceStateStore* store) {
  LOCUS_ASSIGN_OR_RETURN(auto states, store->LoadCompensation());
  std::unique_ptr<CompensationRegistry> registry(new CompensationRegistry(store));
  absl::MutexLock lock(&registry->mutex_);
  for (auto& [source_id, state] : states) {
    registry->PublishLocked(source_id, state);
    registry->states_[source_id] = std::move(state);
  }
  return registry;
}

internal::ElevationCorrections CompensationRegistry::CorrectionsInForce() const {
  absl::MutexLock lock(&in_force_mutex_);
  return in_force_;
}

core::CompensationState CompensationRegistry::State(const std::string& source_id) const {
  absl::MutexLock lock(&mutex_);
  const auto found = states_.find(source_id);
  return found == states_.end() ? core::CompensationState{} : found->second;
}

absl::Status CompensationRegistry::CheckStepIsNew(const std::string& source_id,
                                                  uint64_t step) const {
  absl::MutexLock lock(&mutex_);
  const auto found = states_.find(source_id);
  return core::CheckStepIsNew(found == states_.end() ? core::CompensationState{} : found->second,
                              step, "step");
}

absl::StatusOr<core::CompensationStep> CompensationRegistry::RecordStep(
    const std::string& source_id, uint64_t step, const std::vector<double>& foot_errors_m) {
  absl::MutexLock lock(&mutex_);
  core::CompensationState& current = states_[source_id];
  LOCUS_RETURN_IF_ERROR(core::CheckStepIsNew(current, step, "step"));
  core::CompensationState next = current;
  const core::CompensationStep recorded = core::AdvanceCompensation(&next, step, foot_errors_m);
  LOCUS_RETURN_IF_ERROR(store_->SaveStep(source_id, next));
  current = std::move(next);
  PublishLocked(source_id, current);
  return recorded;
}

absl::StatusOr<core::CompensationState> CompensationRegistry::Configure(
    const proto::ParsedCompensationConfig& config) {
  absl::MutexLock lock(&mutex_);
  core::CompensationState& current = states_[config.source_id];
  core::CompensationState next = current;
  core::ConfigureCompensationState(&next, config.closed_loop, config.gains, config.reset);
  LOCUS_RETURN_IF_ERROR(store_->SaveConfiguration(config.source_id, next, config.reset));
  current = std::move(next);
  PublishLocked(config.source_id, current);
  return current;
}

absl::Status CompensationRegistry::Reload(const std::string& source_id) {
  absl::MutexLock lock(&mutex_);
  LOCUS_ASSIGN_OR_RETURN(std::optional<core::CompensationState> stored,
                         store_->LoadSourceCompensation(source_id));
  core::CompensationState& current = states_[source_id];
  current = stored ? *std::move(stored) : core::CompensationState{};
  PublishLocked(source_id, current);
  return absl::OkStatus();
}

absl::Status CompensationRegistry::ReloadAll() {
  absl::MutexLock lock(&mutex_);
  LOCUS_ASSIGN_OR_RETURN(auto stored, store_->LoadCompensation());
  // A source held here but not stored has the defaults (none in force).
  for (auto& [source_id, state] : states_) {
    if (!stored.contains(source_id)) state = core::CompensationState{};
    PublishLocked(source_id, state);
  }
  for (auto& [source_id, state] : stored) {
    PublishLocked(source_id, state);
    states_[source_id] = std::move(state);
  }
  return absl::OkStatus();
}

void CompensationRegistry::PublishLocked(const std::string& source_id,
                                         const core::CompensationState& state) {
  absl::MutexLock lock(&in_force_mutex_);
  const double delta_z_m = state.CorrectionInForceM();
  if (delta_z_m != 0.0) {
    in_force_[source_id] = delta_z_m;
  } else {
    in_force_.erase(source_id);
  }
}

namespace {

// A world-frame NEWEST map of the source's frames over the square holding
// the foot's disc.
proto::ParsedMapRequest FootMapRequest(const std::string& source_id,
                                       const Eigen::Vector3d& foot_in_world_m) {
  proto::ParsedMapRequest request;
  request.reference_frame = v1::REFERENCE_FRAME_WORLD;
  request.policy = v1::MAP_POLICY_NEWEST;
  request.source_id = source_id;
  const double half_m = 0.5 * core::kFootDiameterM + kFootMapResolutionM;
  const Eigen::Vector2d xy = foot_in_world_m.head<2>();
  request.spec.polygon.vertices_m = {
      xy + Eigen::Vector2d(-half_m, -half_m), xy + Eigen::Vector2d(half_m, -half_m),
      xy + Eigen::Vector2d(half_m, half_m), xy + Eigen::Vector2d(-half_m, half_m)};
  request.spec.resolution_m = kFootMapResolutionM;
  request.spec.policy = core::MapPolicy::kNewest;
  return request;
}

}  // namespace

absl::StatusOr<std::vector<double>> FootElevationErrors(
    const proto::ParsedFootContacts& contacts, const ImageQueue& image_queue,
    const core::LocusSolverOptions& solver, const MapBudget& budget,
    const internal::ElevationCorrections& corrections) {
  std::vector<double> errors;
  for (const Eigen::Vector3d& foot : contacts.feet_in_world_m) {
    LOCUS_ASSIGN_OR_RETURN(
        internal::MapJob job,
        internal::SelectMapJob(FootMapRequest(contacts.source_id, foot), image_queue,
                               solver.band_margin_m, budget, corrections));
    LOCUS_ASSIGN_OR_RETURN(internal::BuiltMap built, internal::BuildMap(job, image_queue, solver));
    errors.push_back(foot.z() - core::MeanElevationOverDisc(built.map, foot.head<2>()));
  }
  return errors;
}

}  // namespace locus::server
