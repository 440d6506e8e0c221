#ifndef LOCUS_TESTS_INTEGRATION_SERVER_PROCESS_H_
#define LOCUS_TESTS_INTEGRATION_SERVER_PROCESS_H_

// The real locus-server as a child process on a loopback port, for the
// integration tests and the soak: started, stopped (SIGTERM) or killed
// (SIGKILL, no shutdown: only what the store made durable survives).

#include <sys/types.h>

#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "tests/integration/child_process.h"

namespace locus::testing {

class ServerProcess {
 public:
  // Starts `program` (a locus-server) with --listen 127.0.0.1:PORT (0: any
  // free port) --store `store_spec` --port_file <work_dir>/port-<n> and
  // `extra_args`, output appended to `log_path`, and waits up to 30 s for
  // it to listen.
  static absl::StatusOr<ServerProcess> Start(
      const std::string& program, const std::string& store_spec, const std::string& work_dir,
      const std::string& log_path, const std::vector<std::string>& extra_args = {}, int port = 0);
  ServerProcess(ServerProcess&&) noexcept = default;
  ServerProcess& operator=(ServerProcess&&) = delete;

  // "127.0.0.1:PORT".
  const std::string& address() const { return address_; }
  int port() const { return port_; }
  pid_t pid() const { return child_->pid(); }

  // SIGTERM, then waits: the exit code (0 for a clean shutdown).
  absl::StatusOr<int> Stop(absl::Duration timeout = absl::Seconds(20));
  // SIGKILL, then waits for it to die.
  absl::Status Kill();
  // Waits up to `timeout` for it to exit by itself: its exit code (128 +
  // signal when killed), DEADLINE_EXCEEDED while it runs.
  absl::StatusOr<int> Wait(absl::Duration timeout) { return child_->Wait(timeout); }

 private:
  ServerProcess(ChildProcess child, int port);
  std::optional<ChildProcess> child_;
  int port_;
  std::string address_;
};

}  // namespace locus::testing

#endif  // LOCUS_TESTS_INTEGRATION_SERVER_PROCESS_H_
