#ifndef LOCUS_STORAGE_SOURCE_STATE_STORE_H_
#define LOCUS_STORAGE_SOURCE_STATE_STORE_H_

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/calibration_fit.h"
#include "core/elevation_compensation.h"

namespace locus::storage {

// Where the server keeps what it knows of each source beyond its frames: the
// elevation-error controller (core::CompensationState: configuration,
// state and history; paper section 6) and the scanner-to-body calibration
// (core::SensorCalibration; section 3), so that a restarted server goes on
// as before. Implementations are thread-safe; every write is durable before
// it returns. The PostgreSQL one, shared by replicas, notifies each change
// to every replica (storage/internal/pg_change_feed.h).
class SourceStateStore {
 public:
  virtual ~SourceStateStore() = default;

  // Every stored source's controller, history oldest first. DATA_LOSS for a
  // damaged entry.
  virtual absl::StatusOr<std::map<std::string, core::CompensationState>> LoadCompensation()
      const = 0;

  // The controller of one source (nullopt when none is stored): what a
  // replica re-reads when another changed it (StoreChanges::source_states).
  // Errors as LoadCompensation's. This default filters LoadCompensation; a
  // store shared by replicas reads the one source.
  virtual absl::StatusOr<std::optional<core::CompensationState>> LoadSourceCompensation(
      const std::string& source_id) const;

  // Stores the state of `source_id` after one step: its configuration and
  // state, and state.history.back() added to its history (history steps the
  // state no longer keeps are dropped). RESOURCE_EXHAUSTED or UNAVAILABLE
  // when the store cannot write.
  virtual absl::Status SaveStep(const std::string& source_id,
                                const core::CompensationState& state) = 0;

  // Stores the configuration and state of `source_id` after a change of
  // configuration; with `history_cleared` its stored history is dropped.
  virtual absl::Status SaveConfiguration(const std::string& source_id,
                                         const core::CompensationState& state,
                                         bool history_cleared) = 0;

  // Every stored source's calibration. DATA_LOSS for a damaged entry.
  virtual absl::StatusOr<std::map<std::string, core::SensorCalibration>> LoadCalibrations()
      const = 0;
  // The calibration of one source (nullopt when none is stored), as
  // LoadSourceCompensation.
  virtual absl::StatusOr<std::optional<core::SensorCalibration>> LoadSourceCalibration(
      const std::string& source_id) const;
  // Stores (replaces) the source's calibration.
  virtual absl::Status SaveCalibration(const std::string& source_id,
                                       const core::SensorCalibration& calibration) = 0;
};

// A store in memory (for --store memory: gone with the process).
std::unique_ptr<SourceStateStore> NewMemorySourceStateStore();

// The RocksDB database in `dir` (created when absent; one process at a time:
// UNAVAILABLE when locked). Keys and values: storage/README.md.
absl::StatusOr<std::unique_ptr<SourceStateStore>> OpenRocksDbSourceStateStore(
    const std::string& dir);

// The store that goes with a --store value: memory for "memory", the
// database DIR/source-state for "rocksdb:DIR" (beside the frames' database,
// which leaves the subdirectory alone). INVALID_ARGUMENT
// naming `--store` for anything else.
absl::StatusOr<std::unique_ptr<SourceStateStore>> OpenSourceStateStore(std::string_view spec);

}  // namespace locus::storage

#endif  // LOCUS_STORAGE_SOURCE_STATE_STORE_H_
