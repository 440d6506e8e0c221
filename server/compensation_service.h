#ifndef LOCUS_SERVER_COMPENSATION_SERVICE_H_
#define LOCUS_SERVER_COMPENSATION_SERVICE_H_

// The server's side of closed-loop elevation error compensation (paper,
// section 6; the controller itself is core/elevation_compensation.h): each
// source's controller, kept durably, the corrections every map applies, and
// the map elevation under reported feet.

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "core/elevation_compensation.h"
#include "core/locus_solver.h"
#include "proto/compensation_conversions.h"
#include "server/image_queue.h"
#include "server/internal/map_job.h"
#include "server/map_budget.h"
#include "storage/source_state_store.h"

namespace locus::server {

// Every source's controller (a source never configured nor reported has
// the defaults: open loop, gains 0.1 and 0.2). Thread-safe; changes are
// written to the store before they take effect, so a restart finds them;
// replicas over one shared store re-read what the others change (Reload),
// so all apply the same correction.
class CompensationRegistry {
 public:
  // Loads every stored controller: the store's status when it cannot.
  // `store` must outlive the registry.
  static absl::StatusOr<std::unique_ptr<CompensationRegistry>> Open(
      storage::SourceStateStore* store);

  // What maps apply now: each source's correction in force (closed loop,
  // delta_z != 0). Cheap: asked by every map request.
  internal::ElevationCorrections CorrectionsInForce() const;

  // The source's controller now (the defaults when it has none).
  core::CompensationState State(const std::string& source_id) const;

  // core::CheckStepIsNew against the source's last step (naming `step`).
  absl::Status CheckStepIsNew(const std::string& source_id, uint64_t step) const;

  // Records the step with its feet's errors (core::AdvanceCompensation),
  // stored before it takes effect. FAILED_PRECONDITION naming `step` when
  // another report of it (or a later one) came first; the store's error
  // when it cannot write (nothing changes then).
  absl::StatusOr<core::CompensationStep> RecordStep(const std::string& source_id, uint64_t step,
                                                    const std::vector<double>& foot_errors_m);

  // Applies a configuration (core::ConfigureCompensationState), stored
  // before it takes effect; the new state, or the store's error.
  absl::StatusOr<core::CompensationState> Configure(const proto::ParsedCompensationConfig& config);

  // Takes the source's controller as the store holds it now (the defaults
  // when it holds none): another replica over a shared store changed it
  // (storage::StoreChanges::source_states). The store's error when it
  // cannot read (nothing changes then).
  absl::Status Reload(const std::string& source_id);
  // Every source's, after changes may have gone unheard (a resync).
  absl::Status ReloadAll();

 private:
  explicit CompensationRegistry(storage::SourceStateStore* store) : store_(store) {}
  void PublishLocked(const std::string& source_id, const core::CompensationState& state)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_);

  storage::SourceStateStore* const store_;
  // Held across a store write: changes to controllers are serialised.
  mutable absl::Mutex mutex_;
  std::map<std::string, core::CompensationState> states_ ABSL_GUARDED_BY(mutex_);
  // A leaf lock, never held across I/O: maps read the corrections here.
  mutable absl::Mutex in_force_mutex_;
  internal::ElevationCorrections in_force_ ABSL_GUARDED_BY(in_force_mutex_);
};

// The map resolution and reference under a foot: WORLD, NEWEST, cells of
// kFootMapResolutionM over the foot's disc.
inline constexpr double kFootMapResolutionM = 0.025;

// e = z_leg - z_map for each foot of `contacts` (NaN where no cell of its
// disc is KNOWN): z_map is core::MeanElevationOverDisc of a world-frame map
// of the source's frames around the foot, built on the caller's thread (a
// map worker) with `corrections` applied. The solver's error (cancellation)
// as it is.
absl::StatusOr<std::vector<double>> FootElevationErrors(
    const proto::ParsedFootContacts& contacts, const ImageQueue& image_queue,
    const core::LocusSolverOptions& solver, const MapBudget& budget,
    const internal::ElevationCorrections& corrections);

}  // namespace locus::server

#endif  // LOCUS_SERVER_COMPENSATION_SERVICE_H_
