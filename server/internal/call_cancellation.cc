#include "server/internal/call_cancellation.h"

#include <chrono>
#include <string>

#include "absl/strings/str_cat.h"

namespace locus::server::internal {

std::function<absl::Status()> CallCancellation(const grpc::CallbackServerContext* context,
                                               absl::string_view method) {
  return [context, method = std::string(method)]() -> absl::Status {
    // The deadline first: a call past it is also cancelled, and the
    // deadline is the better reason.
    if (std::chrono::system_clock::now() >= context->deadline()) {
      return absl::DeadlineExceededError(
          absl::StrCat(method, ": the call's deadline passed; the map was stopped unfinished"));
    }
    if (context->IsCancelled()) {
      return absl::CancelledError(
          absl::StrCat(method, ": the client cancelled the call; the map was stopped unfinished"));
    }
    return absl::OkStatus();
  };
}

}  // namespace locus::server::internal
