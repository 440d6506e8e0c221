#include "tests/integration/server_process.h"

#include <signal.h>

#include <atomic>
#include <utility>

#include "absl/strings/str_cat.h"

namespace locus::testing {

absl::StatusOr<ServerProcess> ServerProcess::Start(
    const std::string& program, const std::string& store_spec, const std::string& work_dir,
    const std::string& log_path, const std::vector<std::string>& extra_args, int port) {
  // Each start writes its own port file: a stale one never answers for it.
  static std::atomic<int> starts{0};
  const std::string port_file = absl::StrCat(work_dir, "/port-", getpid(), "-", ++starts);
  std::vector<std::string> args = {"--listen",    absl::StrCat("127.0.0.1:", port),
                                   "--store",     store_spec,
                                   "--port_file", port_file};
  args.insert(args.end(), extra_args.begin(), extra_args.end());
  absl::StatusOr<ChildProcess> child = ChildProcess::Start(program, args, log_path);
  if (!child.ok()) return child.status();
  absl::StatusOr<int> listening = WaitForPortFile(port_file, absl::Seconds(30));
  if (!listening.ok()) {
    return absl::Status(listening.status().code(),
                        absl::StrCat(program, " did not listen (see ", log_path,
                                     "): ", listening.status().message()));
  }
  return ServerProcess(*std::move(child), *listening);
}

ServerProcess::ServerProcess(ChildProcess child, int port)
    : child_(std::move(child)), port_(port), address_(absl::StrCat("127.0.0.1:", port)) {}

absl::StatusOr<int> ServerProcess::Stop(absl::Duration timeout) {
  child_->Signal(SIGTERM);
  return child_->Wait(timeout);
}

absl::Status ServerProcess::Kill() {
  child_->Signal(SIGKILL);
  return child_->Wait(absl::Seconds(20)).status();
}

}  // namespace locus::testing
