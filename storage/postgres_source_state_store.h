#ifndef LOCUS_STORAGE_POSTGRES_SOURCE_STATE_STORE_H_
#define LOCUS_STORAGE_POSTGRES_SOURCE_STATE_STORE_H_

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "storage/source_state_store.h"

namespace locus::storage {

// The source state in the PostgreSQL database of the frames (`conninfo` as
// for OpenPostgresFrameStore; tables locus_compensation,
// locus_compensation_history, locus_calibration), so that every replica
// over one database starts from the same controller and calibration. Each
// write is one committed transaction. UNAVAILABLE when the database cannot
// be reached; DATA_LOSS for a row that does not parse.
absl::StatusOr<std::unique_ptr<SourceStateStore>> OpenPostgresSourceStateStore(
    const std::string& conninfo);

}  // namespace locus::storage

#endif  // LOCUS_STORAGE_POSTGRES_SOURCE_STATE_STORE_H_
