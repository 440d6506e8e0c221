#ifndef LOCUS_TESTS_INTEGRATION_CHILD_PROCESS_H_
#define LOCUS_TESTS_INTEGRATION_CHILD_PROCESS_H_

// Runs the project's real programs as child processes in tests.

#include <sys/types.h>

#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"

namespace locus::testing {

class ChildProcess {
 public:
  // Starts `program` with `args`, stdout and stderr appended to `log_path`.
  static absl::StatusOr<ChildProcess> Start(const std::string& program,
                                            const std::vector<std::string>& args,
                                            const std::string& log_path);
  ChildProcess(ChildProcess&& other) noexcept : pid_(other.pid_) { other.pid_ = -1; }
  ChildProcess& operator=(ChildProcess&&) = delete;
  // Kills (SIGKILL) a child still running.
  ~ChildProcess();

  // Waits up to `timeout` for the child to exit: its exit code (128 + signal
  // when killed), DEADLINE_EXCEEDED when it still runs.
  absl::StatusOr<int> Wait(absl::Duration timeout);
  // Sends `signal` to the child.
  void Signal(int signal);
  pid_t pid() const { return pid_; }

 private:
  explicit ChildProcess(pid_t pid) : pid_(pid) {}
  pid_t pid_;
};

// Runs a program to completion: its exit code.
absl::StatusOr<int> RunProgram(const std::string& program, const std::vector<std::string>& args,
                               const std::string& log_path, absl::Duration timeout);

// Waits for a file to hold a port number (written by `--port_file`).
absl::StatusOr<int> WaitForPortFile(const std::string& path, absl::Duration timeout);

// A fresh directory under $TMPDIR (or /tmp).
std::string MakeTempDir();

// The whole content of a file, or "" when it cannot be read.
std::string ReadFile(const std::string& path);

// At the end of a test: when it `failed`, prints the programs' output in
// `log` and keeps `dir` for a look; otherwise removes `dir`.
void KeepForALookIfFailed(const std::string& dir, const std::string& log, bool failed);

}  // namespace locus::testing

#endif  // LOCUS_TESTS_INTEGRATION_CHILD_PROCESS_H_
