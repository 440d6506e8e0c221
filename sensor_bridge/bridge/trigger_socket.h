#ifndef LOCUS_SENSOR_BRIDGE_BRIDGE_TRIGGER_SOCKET_H_
#define LOCUS_SENSOR_BRIDGE_BRIDGE_TRIGGER_SOCKET_H_

// The walking system's endpoint on the bridge: a local Unix stream socket.
// The walking system connects (once, or once per move) and writes one line
// per completed body move:
//   move-complete
// and reads one line back once the frame taken at that pose is spooled:
//   acquired <source_id>/<frame_id>
//   error <CODE>: <message>        e.g. the source has ended, the bridge stops
// Lines end with '\n' (a '\r' before it is ignored); an empty line is
// ignored; any other line is answered "error INVALID_ARGUMENT: ...". Moves
// on one connection are answered in order. Nothing but the socket file's
// permissions guards it: it is created 0600, for the bridge's user only.

#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "sensor_bridge/bridge/acquisition_trigger.h"

namespace locus::bridge {

inline constexpr char kMoveCompleteCommand[] = "move-complete";
// Connections served at once; one more is answered RESOURCE_EXHAUSTED.
inline constexpr int kMaxTriggerConnections = 8;

class TriggerSocket {
 public:
  // Listens at `path` (a stale socket file there is replaced; any other file
  // is not: FAILED_PRECONDITION). INVALID_ARGUMENT naming --trigger-socket
  // for a path too long for a Unix socket (107 bytes).
  static absl::StatusOr<std::unique_ptr<TriggerSocket>> Listen(const std::string& path,
                                                               AcquisitionTrigger& trigger);
  // Stops serving (close the trigger first, so that no connection waits on
  // it) and removes the socket file.
  ~TriggerSocket();

  const std::string& path() const { return path_; }

 private:
  TriggerSocket(std::string path, int listen_fd, int wake_fds[2], AcquisitionTrigger& trigger);
  void AcceptLoop();
  void Serve(int fd);

  const std::string path_;
  const int listen_fd_;
  const int wake_read_fd_;  // readable once the socket stops
  const int wake_write_fd_;
  AcquisitionTrigger& trigger_;
  std::atomic<int> active_{0};  // connections being served
  std::mutex mutex_;
  std::vector<std::thread> connections_;  // guarded by mutex_
  std::thread acceptor_;
};

// The walking system's side, for tools and tests: connects to `path`, sends
// one move-complete and returns the answer line (without its newline).
// UNAVAILABLE when nothing listens; DEADLINE_EXCEEDED after `timeout`.
absl::StatusOr<std::string> SendMoveComplete(const std::string& path, absl::Duration timeout);

}  // namespace locus::bridge

#endif  // LOCUS_SENSOR_BRIDGE_BRIDGE_TRIGGER_SOCKET_H_
