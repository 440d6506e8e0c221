#ifndef LOCUS_CORE_STATUS_MACROS_H_
#define LOCUS_CORE_STATUS_MACROS_H_

// Abseil 20220623 (Debian 12) ships no status macros; these are the project's.

#include "absl/status/status.h"
#include "absl/status/statusor.h"

#define LOCUS_STATUS_CONCAT_INNER_(a, b) a##b
#define LOCUS_STATUS_CONCAT_(a, b) LOCUS_STATUS_CONCAT_INNER_(a, b)

// Returns the status of `expr` from the enclosing function when it is not OK.
// Not const: the return moves it (into a StatusOr too) instead of copying.
#define LOCUS_RETURN_IF_ERROR(expr)                \
  do {                                             \
    ::absl::Status locus_status_ = (expr);         \
    if (!locus_status_.ok()) return locus_status_; \
  } while (false)

// `LOCUS_ASSIGN_OR_RETURN(auto x, F());` declares x from an OK StatusOr, or
// returns its status from the enclosing function.
#define LOCUS_ASSIGN_OR_RETURN(lhs, expr) \
  LOCUS_ASSIGN_OR_RETURN_IMPL_(LOCUS_STATUS_CONCAT_(locus_statusor_, __LINE__), lhs, expr)

#define LOCUS_ASSIGN_OR_RETURN_IMPL_(statusor, lhs, expr)  \
  auto statusor = (expr);                                  \
  if (!statusor.ok()) return std::move(statusor).status(); \
  lhs = std::move(statusor).value()

#endif  // LOCUS_CORE_STATUS_MACROS_H_
