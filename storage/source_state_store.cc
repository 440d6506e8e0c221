#include "storage/source_state_store.h"

#include <mutex>
#include <utility>

#include "absl/strings/str_cat.h"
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

}  // namespace

std::unique_ptr<SourceStateStore> NewMemorySourceStateStore() {
  return std::make_unique<MemorySourceStateStore>();
}

absl::StatusOr<std::unique_ptr<SourceStateStore>> OpenSourceStateStore(std::string_view spec) {
  if (spec == "memory") return NewMemorySourceStateStore();
  constexpr std::string_view kRocksDbPrefix = "rocksdb:";
  if (spec.starts_with(kRocksDbPrefix) && spec.size() > kRocksDbPrefix.size()) {
    return OpenRocksDbSourceStateStore(std::string(spec.substr(kRocksDbPrefix.size())) +
                                       "/source-state");
  }
  constexpr std::string_view kPostgresPrefix = "postgres:";
  if (spec.starts_with(kPostgresPrefix) && spec.size() > kPostgresPrefix.size()) {
#ifdef LOCUS_HAVE_POSTGRES
    return OpenPostgresSourceStateStore(std::string(spec.substr(kPostgresPrefix.size())));
#else
    return absl::InvalidArgumentError(
        "--store: this build has no PostgreSQL store (configure with libpq: LOCUS_POSTGRES)");
#endif
  }
  return absl::InvalidArgumentError(
      absl::StrCat("--store: expected \"memory\", \"rocksdb:DIR\" or \"postgres:URI\", got \"",
                   absl::string_view(spec.data(), spec.size()), "\""));
}

}  // namespace locus::storage
