#include "storage/internal/pg_change_feed.h"

#include <poll.h>

#include <memory>
#include <utility>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "program/logging.h"

namespace locus::storage::internal {
namespace {

// How often the thread looks up from a quiet socket to see if it must stop.
constexpr int kPollMs = 200;
constexpr int kReconnectMs = 1000;

// Adds the change a payload names; false for one not of this format.
bool AddChange(std::string_view payload, StoreChanges* changes) {
  if (payload.size() < 4 || payload[1] != ' ') return false;
  const std::size_t space = payload.find(' ', 2);
  if (space == std::string_view::npos) return false;
  FrameKey key;
  if (!absl::SimpleAtoi(AsAbsl(payload.substr(2, space - 2)), &key.frame_id)) return false;
  key.source_id = std::string(payload.substr(space + 1));
  if (payload[0] == 's') {
    changes->stored.push_back(std::move(key));
  } else if (payload[0] == 'r') {
    changes->reclaimed.push_back(std::move(key));
  } else {
    return false;
  }
  return true;
}

}  // namespace

std::string PgChangePayload(char kind, const FrameKey& key) {
  return absl::StrCat(std::string(1, kind), " ", key.frame_id, " ", key.source_id);
}

PgChangeFeed::PgChangeFeed(std::string conninfo, std::string name, std::function<bool(int)> own,
                           StoreChangeListener listener)
    : conninfo_(std::move(conninfo)),
      name_(std::move(name)),
      own_(std::move(own)),
      listener_(std::move(listener)),
      thread_([this] { Run(); }) {}

PgChangeFeed::~PgChangeFeed() {
  stopping_ = true;
  thread_.join();
}

void PgChangeFeed::Run() {
  while (!stopping_) {
    absl::StatusOr<std::unique_ptr<PgConnection>> conn = PgConnection::Connect(conninfo_, name_);
    absl::Status listening = conn.status();
    if (listening.ok()) {
      listening = (*conn)->ExecScript(
          absl::StrCat("LISTEN ", kPgFramesChannel, "; LISTEN ", kPgSourceStateChannel), "LISTEN");
    }
    if (listening.ok()) {
      // What was sent before LISTEN (since the store was listed, or while
      // the connection was lost) went unheard, of frames and of source
      // state alike.
      listener_(StoreChanges{.resync = true});
      Listen(**conn);
      if (stopping_) return;
      program::Log(
          program::LogLevel::kWarning, "replica_feed_lost",
          {{"store", name_},
           {"message", "lost the connection that hears other replicas' frames; reconnecting"}});
    }
    for (int waited = 0; waited < kReconnectMs && !stopping_; waited += kPollMs) {
      ::poll(nullptr, 0, kPollMs);
    }
  }
}

void PgChangeFeed::Listen(PgConnection& conn) {
  PGconn* raw = conn.raw();
  while (!stopping_) {
    pollfd fd{PQsocket(raw), POLLIN, 0};
    if (fd.fd < 0) return;
    if (::poll(&fd, 1, kPollMs) < 0) return;
    if (PQconsumeInput(raw) == 0 || PQstatus(raw) != CONNECTION_OK) return;
    StoreChanges changes;
    while (PGnotify* notify = PQnotifies(raw)) {
      if (std::string_view(notify->relname) == kPgSourceStateChannel) {
        changes.source_states.emplace_back(notify->extra);
      } else if (!own_(notify->be_pid)) {
        AddChange(notify->extra, &changes);
      }
      PQfreemem(notify);
    }
    if (!changes.stored.empty() || !changes.reclaimed.empty() || !changes.source_states.empty()) {
      listener_(changes);
    }
  }
}

}  // namespace locus::storage::internal
