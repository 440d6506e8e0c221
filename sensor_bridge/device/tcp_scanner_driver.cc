#include "sensor_bridge/device/tcp_scanner_driver.h"

#include <fcntl.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <limits>
#include <utility>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "sensor_bridge/device/raw_scan_format.h"

namespace locus::device {
namespace {

// "host:port" or "[v6]:port" split; false when there is no port.
bool SplitHostPort(const std::string& address, std::string& host, std::string& port) {
  const std::size_t colon = address.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == address.size()) return false;
  host = address.substr(0, colon);
  port = address.substr(colon + 1);
  if (host.size() > 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
  }
  int number = 0;
  return absl::SimpleAtoi(port, &number) && number > 0 && number < 65536;
}

absl::Status Errno(absl::string_view what) {
  return absl::UnavailableError(absl::StrCat(what, ": ", std::strerror(errno)));
}

}  // namespace

absl::Status TcpScannerOptions::Validate() const {
  std::string host, port;
  if (!SplitHostPort(address, host, port)) {
    return absl::InvalidArgumentError(absl::StrCat("--device: \"", address, "\" is not host:port"));
  }
  for (const auto& [value, name] :
       {std::pair{io_timeout, "io_timeout"}, std::pair{initial_backoff, "initial_backoff"},
        std::pair{max_backoff, "max_backoff"}}) {
    if (value <= absl::ZeroDuration() || value == absl::InfiniteDuration()) {
      return absl::InvalidArgumentError(
          absl::StrCat("TcpScannerOptions.", name, ": must be finite and > 0"));
    }
  }
  if (give_up_after <= absl::ZeroDuration()) {
    return absl::InvalidArgumentError("TcpScannerOptions.give_up_after: must be > 0");
  }
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<TcpScannerDriver>> TcpScannerDriver::Create(
    TcpScannerOptions options) {
  if (absl::Status valid = options.Validate(); !valid.ok()) return valid;
  return std::unique_ptr<TcpScannerDriver>(new TcpScannerDriver(std::move(options)));
}

TcpScannerDriver::TcpScannerDriver(TcpScannerOptions options) : options_(std::move(options)) {
  SplitHostPort(options_.address, host_, port_);
}

TcpScannerDriver::~TcpScannerDriver() { Disconnect(); }

void TcpScannerDriver::Disconnect() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

absl::Status TcpScannerDriver::Connect() {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  if (const int rc = ::getaddrinfo(host_.c_str(), port_.c_str(), &hints, &found); rc != 0) {
    return absl::UnavailableError(
        absl::StrCat("cannot resolve ", options_.address, ": ", ::gai_strerror(rc)));
  }
  absl::Status last = absl::UnavailableError(absl::StrCat("no address for ", options_.address));
  for (addrinfo* a = found; a != nullptr && fd_ < 0; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK, a->ai_protocol);
    if (fd < 0) {
      last = Errno("socket");
      continue;
    }
    // A non-blocking connect bounded by io_timeout, then blocking reads
    // bounded by it too (SO_RCVTIMEO).
    if (::connect(fd, a->ai_addr, a->ai_addrlen) != 0 && errno != EINPROGRESS) {
      last = Errno(absl::StrCat("connecting to ", options_.address));
      ::close(fd);
      continue;
    }
    pollfd p{fd, POLLOUT, 0};
    const int ready =
        ::poll(&p, 1, static_cast<int>(absl::ToInt64Milliseconds(options_.io_timeout)));
    int error = 0;
    socklen_t length = sizeof(error);
    if (ready <= 0 || ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &error, &length) != 0 || error != 0) {
      last = absl::UnavailableError(
          absl::StrCat("connecting to ", options_.address, ": ",
                       ready == 0 ? "timed out" : std::strerror(error != 0 ? error : errno)));
      ::close(fd);
      continue;
    }
    ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
    const timeval timeout = absl::ToTimeval(options_.io_timeout);
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout));
    const int on = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_KEEPALIVE, &on, sizeof(on));
    fd_ = fd;
  }
  ::freeaddrinfo(found);
  if (fd_ < 0) return last;
  ++connections_;
  return absl::OkStatus();
}

absl::Status TcpScannerDriver::ReadExactly(std::size_t size, std::string& out,
                                           std::size_t& so_far) {
  out.resize(size);
  std::size_t got = 0;
  while (got < size) {
    const ssize_t n = ::recv(fd_, out.data() + got, size - got, 0);
    if (n > 0) {
      got += static_cast<std::size_t>(n);
      so_far += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    const std::string where =
        so_far == 0 ? "before a frame" : absl::StrCat("after ", so_far, " bytes of a frame");
    if (n == 0)
      return absl::UnavailableError(absl::StrCat("the scanner closed the connection ", where));
    if (errno == EAGAIN || errno == EWOULDBLOCK) {
      return absl::DeadlineExceededError(
          absl::StrCat("no data for ", absl::FormatDuration(options_.io_timeout), " ", where));
    }
    return Errno(absl::StrCat("reading ", where));
  }
  return absl::OkStatus();
}

absl::Status TcpScannerDriver::AwaitFrame(absl::Time give_up) {
  pollfd p{fd_, POLLIN, 0};
  while (true) {
    int wait_ms = -1;
    if (give_up != absl::InfiniteFuture()) {
      wait_ms = static_cast<int>(std::clamp<int64_t>(
          absl::ToInt64Milliseconds(give_up - absl::Now()), 0, std::numeric_limits<int>::max()));
    }
    const int ready = ::poll(&p, 1, wait_ms);
    if (ready > 0) return absl::OkStatus();  // a byte, or the peer's end: recv says which
    if (ready == 0) return absl::DeadlineExceededError("no frame came");
    if (errno != EINTR) return Errno("waiting for a frame");
  }
}

absl::StatusOr<RawScan> TcpScannerDriver::ReadScan(absl::Time give_up) {
  if (absl::Status waited = AwaitFrame(give_up); !waited.ok()) {
    return absl::Status(waited.code(),
                        absl::StrCat("scanner ", options_.address, ": ", waited.message()));
  }
  std::size_t so_far = 0;
  const auto dropped = [&](const absl::Status& cause) {
    if (so_far > 0) ++partial_frames_dropped_;
    return absl::Status(cause.code(),
                        absl::StrCat("scanner ", options_.address, ": ", cause.message(),
                                     so_far > 0 ? "; the partial frame is dropped" : ""));
  };
  std::string header;
  if (absl::Status read = ReadExactly(kFixedHeaderBytes, header, so_far); !read.ok()) {
    return dropped(read);
  }
  absl::StatusOr<std::size_t> header_bytes = RawScanHeaderBytes(header);
  if (!header_bytes.ok()) return dropped(header_bytes.status());
  std::string legs;
  if (absl::Status read = ReadExactly(*header_bytes - kFixedHeaderBytes, legs, so_far);
      !read.ok()) {
    return dropped(read);
  }
  header += legs;
  absl::StatusOr<RawScanHeader> decoded = DecodeRawScanHeader(header);
  if (!decoded.ok()) return dropped(decoded.status());
  std::string payload;
  if (absl::Status read = ReadExactly(decoded->payload_bytes, payload, so_far); !read.ok()) {
    return dropped(read);
  }
  absl::StatusOr<RawScan> scan = DecodeRawScanPayload(*std::move(decoded), payload);
  if (!scan.ok()) return dropped(scan.status());
  return scan;
}

absl::StatusOr<RawScan> TcpScannerDriver::NextScan() {
  const absl::Time give_up = options_.give_up_after == absl::InfiniteDuration()
                                 ? absl::InfiniteFuture()
                                 : absl::Now() + options_.give_up_after;
  absl::Duration backoff = options_.initial_backoff;
  while (true) {
    absl::Status problem;
    if (fd_ < 0) problem = Connect();
    if (problem.ok()) {
      absl::StatusOr<RawScan> scan = ReadScan(give_up);
      if (scan.ok()) return scan;
      problem = scan.status();
      // The stream's position is unknown after any problem: only a new
      // connection starts at a frame boundary again.
      Disconnect();
    }
    if (absl::Now() + backoff > give_up) {
      return absl::UnavailableError(
          absl::StrCat("no whole frame from the scanner at ", options_.address, " for ",
                       absl::FormatDuration(options_.give_up_after), ": ", problem.message()));
    }
    if (options_.on_problem) options_.on_problem(problem, backoff);
    absl::SleepFor(backoff);
    backoff = std::min(2 * backoff, options_.max_backoff);
  }
}

}  // namespace locus::device
