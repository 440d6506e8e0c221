#include "storage/internal/write_probe.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

#include "absl/strings/str_cat.h"

namespace locus::storage::internal {
namespace {

absl::Status ProbeError(const std::string& path, const char* step, int error) {
  const std::string message = absl::StrCat(path, ": ", step, ": ", std::strerror(error),
                                           " (the directory takes no writes)");
  if (error == ENOSPC || error == EDQUOT) return absl::ResourceExhaustedError(message);
  return absl::UnavailableError(message);
}

}  // namespace

absl::Status ProbeWritable(const std::string& dir) {
  const std::string path = dir + "/locus-write-probe.tmp";
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) return ProbeError(path, "creating", errno);
  const std::vector<char> block(std::size_t{64} * 1024, '\0');
  absl::Status status;
  for (std::size_t written = 0; status.ok() && written < kWriteProbeBytes;) {
    const ssize_t n = ::write(fd, block.data(), block.size());
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      status = ProbeError(path, "writing", n < 0 ? errno : ENOSPC);
    } else {
      written += static_cast<std::size_t>(n);
    }
  }
  if (status.ok() && ::fsync(fd) != 0) status = ProbeError(path, "syncing", errno);
  ::close(fd);
  ::unlink(path.c_str());
  return status;
}

}  // namespace locus::storage::internal
