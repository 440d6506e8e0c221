#include "sensor_bridge/bridge/trigger_socket.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"

namespace locus::bridge {
namespace {

absl::Status Errno(absl::StatusCode code, const std::string& what) {
  return absl::Status(code, absl::StrCat(what, ": ", std::strerror(errno)));
}

absl::StatusOr<sockaddr_un> Address(const std::string& path) {
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  if (path.empty() || path.size() >= sizeof(address.sun_path)) {
    return absl::InvalidArgumentError(absl::StrCat("--trigger-socket: \"", path, "\" must be 1 to ",
                                                   sizeof(address.sun_path) - 1, " bytes long"));
  }
  std::memcpy(address.sun_path, path.data(), path.size());
  return address;
}

bool WriteAll(int fd, const std::string& data) {
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::send(fd, data.data() + done, data.size() - done, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

std::string Answer(AcquisitionTrigger& trigger, std::string line) {
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line != kMoveCompleteCommand) {
    return absl::StrCat("error INVALID_ARGUMENT: unknown command \"", line, "\" (expected ",
                        kMoveCompleteCommand, ")\n");
  }
  const absl::StatusOr<std::string> acquired = trigger.Fire();
  if (acquired.ok()) return absl::StrCat("acquired ", *acquired, "\n");
  return absl::StrCat("error ", absl::StatusCodeToString(acquired.status().code()), ": ",
                      acquired.status().message(), "\n");
}

}  // namespace

absl::StatusOr<std::unique_ptr<TriggerSocket>> TriggerSocket::Listen(const std::string& path,
                                                                     AcquisitionTrigger& trigger) {
  absl::StatusOr<sockaddr_un> address = Address(path);
  if (!address.ok()) return address.status();
  struct stat existing {};
  if (::lstat(path.c_str(), &existing) == 0) {
    if (!S_ISSOCK(existing.st_mode)) {
      return absl::FailedPreconditionError(
          absl::StrCat("--trigger-socket: ", path, " exists and is not a socket"));
    }
    ::unlink(path.c_str());  // left by a bridge that died
  }
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return Errno(absl::StatusCode::kInternal, "--trigger-socket: socket");
  // 0600 from the start: no other user may trigger acquisitions.
  const mode_t old_mask = ::umask(0177);
  const int bound = ::bind(fd, reinterpret_cast<const sockaddr*>(&*address), sizeof(*address));
  ::umask(old_mask);
  if (bound != 0 || ::listen(fd, kMaxTriggerConnections) != 0) {
    const absl::Status error =
        Errno(absl::StatusCode::kFailedPrecondition, absl::StrCat("--trigger-socket: ", path));
    ::close(fd);
    return error;
  }
  int wake[2];
  if (::pipe2(wake, O_CLOEXEC) != 0) {
    ::close(fd);
    return Errno(absl::StatusCode::kInternal, "--trigger-socket: pipe");
  }
  return std::unique_ptr<TriggerSocket>(new TriggerSocket(path, fd, wake, trigger));
}

TriggerSocket::TriggerSocket(std::string path, int listen_fd, int wake_fds[2],
                             AcquisitionTrigger& trigger)
    : path_(std::move(path)),
      listen_fd_(listen_fd),
      wake_read_fd_(wake_fds[0]),
      wake_write_fd_(wake_fds[1]),
      trigger_(trigger) {
  acceptor_ = std::thread([this] { AcceptLoop(); });
}

TriggerSocket::~TriggerSocket() {
  ::close(wake_write_fd_);  // wakes every poll below
  acceptor_.join();
  std::vector<std::thread> connections;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    connections.swap(connections_);
  }
  for (std::thread& connection : connections) connection.join();
  ::close(listen_fd_);
  ::close(wake_read_fd_);
  ::unlink(path_.c_str());
}

void TriggerSocket::AcceptLoop() {
  while (true) {
    pollfd fds[2] = {{listen_fd_, POLLIN, 0}, {wake_read_fd_, POLLIN, 0}};
    if (::poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      return;
    }
    if (fds[1].revents != 0) return;
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
    if (fd < 0) continue;
    if (active_.load() >= kMaxTriggerConnections) {
      WriteAll(fd, "error RESOURCE_EXHAUSTED: too many walking-system connections\n");
      ::close(fd);
      continue;
    }
    ++active_;
    std::lock_guard<std::mutex> lock(mutex_);
    connections_.emplace_back([this, fd] {
      Serve(fd);
      ::close(fd);
      --active_;
    });
  }
}

void TriggerSocket::Serve(int fd) {
  std::string buffer;
  char chunk[256];
  while (true) {
    pollfd fds[2] = {{fd, POLLIN, 0}, {wake_read_fd_, POLLIN, 0}};
    if (::poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      return;
    }
    if (fds[1].revents != 0) return;
    const ssize_t n = ::recv(fd, chunk, sizeof(chunk), 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;  // the walking system hung up
    buffer.append(chunk, static_cast<std::size_t>(n));
    for (std::size_t end; (end = buffer.find('\n')) != std::string::npos;) {
      std::string line = buffer.substr(0, end);
      buffer.erase(0, end + 1);
      if (line.empty() || line == "\r") continue;
      if (!WriteAll(fd, Answer(trigger_, std::move(line)))) return;
    }
    if (buffer.size() > 4096) {
      WriteAll(fd, "error INVALID_ARGUMENT: line longer than 4096 bytes\n");
      return;
    }
  }
}

absl::StatusOr<std::string> SendMoveComplete(const std::string& path, absl::Duration timeout) {
  absl::StatusOr<sockaddr_un> address = Address(path);
  if (!address.ok()) return address.status();
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return Errno(absl::StatusCode::kInternal, "socket");
  const auto fail = [fd](absl::Status status) {
    ::close(fd);
    return status;
  };
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&*address), sizeof(*address)) != 0) {
    return fail(Errno(absl::StatusCode::kUnavailable, absl::StrCat("connecting to ", path)));
  }
  if (!WriteAll(fd, absl::StrCat(kMoveCompleteCommand, "\n"))) {
    return fail(Errno(absl::StatusCode::kUnavailable, absl::StrCat("writing to ", path)));
  }
  const absl::Time deadline = absl::Now() + timeout;
  std::string answer;
  char c = 0;
  while (true) {
    const int64_t left_ms = absl::ToInt64Milliseconds(deadline - absl::Now());
    pollfd pfd{fd, POLLIN, 0};
    const int ready = left_ms > 0 ? ::poll(&pfd, 1, static_cast<int>(left_ms)) : 0;
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) {
      return fail(absl::DeadlineExceededError(
          absl::StrCat("no answer from ", path, " within ", absl::FormatDuration(timeout))));
    }
    const ssize_t n = ::recv(fd, &c, 1, 0);
    if (n <= 0) {
      return fail(absl::UnavailableError(absl::StrCat(path, " hung up before answering")));
    }
    if (c == '\n') break;
    answer.push_back(c);
  }
  ::close(fd);
  return answer;
}

}  // namespace locus::bridge
