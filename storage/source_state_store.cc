#include "storage/source_state_store.h"

#include <mutex>
#include <utility>

#include "absl/status/status.h"
#include "core/status_macros.h"
#include "storage/store_spec.h"
#ifdef LOCUS_HAVE_POSTGRES
#include "storage/postgres_source_state_store.h"
#endif

namespace locus::storage {
namespace {

// Everything of `from` but its history (a step appends one entry, not a
// copy of up to kMaxCompensationHistory).
void CopyAllButHistory(const core::CompensationState& from, core::CompensationState* to) {
  to->closed_loop = from.closed_loop;
  to->gains = from.gains;
  to->integral_error_m = from.integral_error_m;
  to->delta_z_m = from.delta_z_m;
  to->steps = from.steps;
  to->last_step = from.last_step;
}

// Keeps a copy of each source's state: what a restart of the same process
// object would find (tests), nothing beyond the process.
class MemorySourceStateStore final : public SourceStateStore {
 public:
  absl::StatusOr<std::map<std::string, core::CompensationState>> LoadCompensation() const override {
    std::lock_guard<std::mutex> lock(mu_);
    return states_;
  }
  absl::StatusOr<std::map<std::string, core::SensorCalibration>> LoadCalibrations() const override {
    std::lock_guard<std::mutex> lock(mu_);
    return calibrations_;
  }
  absl::Status SaveCalibration(const std::string& source_id,
                               const core::SensorCalibration& calibration) override {
    std::lock_guard<std::mutex> lock(mu_);
    calibrations_[source_id] = calibration;
    return absl::OkStatus();
  }
  absl::Status SaveStep(const std::string& source_id,
                        const core::CompensationState& state) override {
    std::lock_guard<std::mutex> lock(mu_);
    core::CompensationState& kept = states_[source_id];
    CopyAllButHistory(state, &kept);
    if (!state.history.empty()) kept.history.push_back(state.history.back());
    while (kept.history.size() > state.history.size()) kept.history.pop_front();
    return absl::OkStatus();
  }
  absl::Status SaveConfiguration(const std::string& source_id, const core::CompensationState& state,
                                 bool history_cleared) override {
    std::lock_guard<std::mutex> lock(mu_);
    core::CompensationState& kept = states_[source_id];
    CopyAllButHistory(state, &kept);
    if (history_cleared) kept.history.clear();
    return absl::OkStatus();
  }

 private:
  mutable std::mutex mu_;
  std::map<std::string, core::CompensationState> states_;
  std::map<std::string, core::SensorCalibration> calibrations_;
};

// The entry of `source_id` in everything `all` loaded.
template <typename Value>
absl::StatusOr<std::optional<Value>> OneOf(absl::StatusOr<std::map<std::string, Value>> all,
                                           const std::string& source_id) {
  LOCUS_RETURN_IF_ERROR(all.status());
  const auto found = all->find(source_id);
  if (found == all->end()) return std::nullopt;
  return std::move(found->second);
}

}  // namespace

absl::StatusOr<std::optional<core::CompensationState>> SourceStateStore::LoadSourceCompensation(
    const std::string& source_id) const {
  return OneOf(LoadCompensation(), source_id);
}

absl::StatusOr<std::optional<core::SensorCalibration>> SourceStateStore::LoadSourceCalibration(
    const std::string& source_id) const {
  return OneOf(LoadCalibrations(), source_id);
}

std::unique_ptr<SourceStateStore> NewMemorySourceStateStore() {
  return std::make_unique<MemorySourceStateStore>();
}

absl::StatusOr<std::unique_ptr<SourceStateStore>> OpenSourceStateStore(std::string_view spec) {
  LOCUS_ASSIGN_OR_RETURN(const StoreSpec parsed, ParseStoreSpec(spec));
  switch (parsed.kind) {
    case StoreSpec::Kind::kMemory:
      return NewMemorySourceStateStore();
    case StoreSpec::Kind::kRocksDb:
      return OpenRocksDbSourceStateStore(parsed.location + "/source-state");
    case StoreSpec::Kind::kPostgres:
#ifdef LOCUS_HAVE_POSTGRES
      return OpenPostgresSourceStateStore(parsed.location);
#else
      break;  // ParseStoreSpec refuses it in this build
#endif
  }
  return absl::InternalError("--store: unhandled kind");
}

}  // namespace locus::storage
