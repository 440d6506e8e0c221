#ifndef LOCUS_STORAGE_INTERNAL_PG_CHANGE_FEED_H_
#define LOCUS_STORAGE_INTERNAL_PG_CHANGE_FEED_H_

// What other replicas change in a shared PostgreSQL frame store, heard
// through LISTEN/NOTIFY: each Put's transaction notifies channel
// `locus_frames` with "s FRAME_ID SOURCE_ID" for a frame it stored and
// "r FRAME_ID SOURCE_ID" for each it reclaimed; PostgreSQL delivers them on
// COMMIT, so a listener never hears of a frame it cannot read. The same
// connection LISTENs on `locus_source_state`, which each write transaction
// of the PostgreSQL SourceStateStore notifies with the source's id: one
// connection a replica hears everything on.

#include <atomic>
#include <functional>
#include <string>
#include <thread>

#include "storage/frame_store.h"
#include "storage/internal/pg_connection.h"

namespace locus::storage::internal {

inline constexpr char kPgFramesChannel[] = "locus_frames";
inline constexpr char kPgSourceStateChannel[] = "locus_source_state";

// The payload of a notification of `key` ('s' stored, 'r' reclaimed).
std::string PgChangePayload(char kind, const FrameKey& key);

// A thread with a connection of its own that LISTENs and calls `listener`
// with the frame changes of other connections (not those `own` says are the
// store's own backends) and every source-state change. Each time it starts listening (first, and
// after reconnecting, every second, to a lost connection) it calls the listener with resync set:
// what was sent before is unheard, the listener compares List() with what it holds.
class PgChangeFeed {
 public:
  PgChangeFeed(std::string conninfo, std::string name, std::function<bool(int pid)> own,
               StoreChangeListener listener);
  // Stops the thread, waiting for a call of the listener in progress.
  ~PgChangeFeed();
  PgChangeFeed(const PgChangeFeed&) = delete;
  PgChangeFeed& operator=(const PgChangeFeed&) = delete;

 private:
  void Run();
  // Listens on `conn` until it is lost or the feed stops.
  void Listen(PgConnection& conn);

  const std::string conninfo_;
  const std::string name_;
  const std::function<bool(int pid)> own_;
  const StoreChangeListener listener_;
  std::atomic<bool> stopping_{false};
  std::thread thread_;
};

}  // namespace locus::storage::internal

#endif  // LOCUS_STORAGE_INTERNAL_PG_CHANGE_FEED_H_
