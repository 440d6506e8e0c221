#ifndef LOCUS_SENSOR_BRIDGE_SIM_INTERNAL_CHECK_H_
#define LOCUS_SENSOR_BRIDGE_SIM_INTERNAL_CHECK_H_

#include <cstdio>
#include <cstdlib>

#include "absl/status/status.h"

namespace locus::sim::internal {

// Aborts with the status message when `status` is not OK: for arguments that
// a caller must have validated (a broken invariant, not a recoverable error).
inline void CheckOk(const absl::Status& status, const char* where) {
  if (status.ok()) return;
  std::fprintf(stderr, "locus_sim: %s: %s\n", where, status.ToString().c_str());
  std::abort();
}

}  // namespace locus::sim::internal

#endif  // LOCUS_SENSOR_BRIDGE_SIM_INTERNAL_CHECK_H_
