#include "server/source_state_sync.h"

#include <set>
#include <string>

#include "program/logging.h"

namespace locus::server {
namespace {

void WarnUnread(const std::string& what, const absl::Status& status) {
  program::Log(program::LogLevel::kWarning, "source_state_not_reread",
               {{"message",
                 "cannot re-read the source state another replica changed; keeping "
                 "what is held until the next change"},
                {"source", what},
                {"code", absl::StatusCodeToString(status.code())},
                {"reason", status.message()}});
}

}  // namespace

void ApplySourceStateChanges(const storage::StoreChanges& changes,
                             CompensationRegistry& compensation, CalibrationRegistry& calibration) {
  if (changes.resync) {
    if (absl::Status read = compensation.ReloadAll(); !read.ok()) WarnUnread("(all)", read);
    if (absl::Status read = calibration.ReloadAll(); !read.ok()) WarnUnread("(all)", read);
    return;
  }
  // One transaction may notify a source once per statement; read it once.
  const std::set<std::string> sources(changes.source_states.begin(), changes.source_states.end());
  for (const std::string& source_id : sources) {
    if (absl::Status read = compensation.Reload(source_id); !read.ok()) {
      WarnUnread(source_id, read);
    }
    if (absl::Status read = calibration.Reload(source_id); !read.ok()) WarnUnread(source_id, read);
  }
}

SourceStateSync::SourceStateSync(ImageQueue* queue, CompensationRegistry* compensation,
                                 CalibrationRegistry* calibration)
    : queue_(queue) {
  queue_->ForwardStoreChanges([compensation, calibration](const storage::StoreChanges& changes) {
    ApplySourceStateChanges(changes, *compensation, *calibration);
  });
  ApplySourceStateChanges(storage::StoreChanges{.resync = true}, *compensation, *calibration);
}

SourceStateSync::~SourceStateSync() { queue_->ForwardStoreChanges({}); }

}  // namespace locus::server
