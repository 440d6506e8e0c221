#include "sensor_bridge/bridge/internal/spool_files.h"

#include <fcntl.h>
#include <unistd.h>
#include <zlib.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "absl/strings/str_cat.h"

namespace locus::bridge::internal {
namespace {

namespace fs = std::filesystem;

constexpr uint32_t kFileMagic = 0x3150534C;  // "LSP1" read as a little-endian u32
constexpr uint32_t kFileVersion = 1;

// The whole of `data` in `path`, fsynced.
absl::Status WriteAndSync(const std::string& path, const std::string& data) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return Errno("creating", path);
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd, data.data() + done, data.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      absl::Status error = Errno("writing", path);
      ::close(fd);
      return error;
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    absl::Status error = Errno("fsync of", path);
    ::close(fd);
    return error;
  }
  if (::close(fd) != 0) return Errno("closing", path);
  return absl::OkStatus();
}

absl::Status SyncDirectory(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return Errno("opening", dir);
  const int synced = ::fsync(fd);
  ::close(fd);
  if (synced != 0) return Errno("fsync of", dir);
  return absl::OkStatus();
}

void PutLe(uint64_t value, int bytes, std::string* out) {
  for (int i = 0; i < bytes; ++i) out->push_back(static_cast<char>((value >> (8 * i)) & 0xFF));
}

uint64_t GetLe(std::string_view bytes, std::size_t at, int count) {
  uint64_t value = 0;
  for (int i = count - 1; i >= 0; --i) value = (value << 8) | static_cast<uint8_t>(bytes[at + i]);
  return value;
}

uint32_t Crc32(std::string_view data) {
  return static_cast<uint32_t>(
      ::crc32(0L, reinterpret_cast<const Bytef*>(data.data()), static_cast<uInt>(data.size())));
}

}  // namespace

absl::Status Errno(const std::string& what, const std::string& path) {
  return absl::FailedPreconditionError(absl::StrCat(what, " ", path, ": ", std::strerror(errno)));
}

// Writes `data` to `path` so that a crash leaves the old file or the new
// one, never a mix: a temporary file, fsynced, renamed over it, the
// directory fsynced.
absl::Status ReplaceDurably(const std::string& tmp, const std::string& path,
                            const std::string& data) {
  if (absl::Status written = WriteAndSync(tmp, data); !written.ok()) return written;
  if (::rename(tmp.c_str(), path.c_str()) != 0) return Errno("renaming to", path);
  return SyncDirectory(fs::path(path).parent_path().string());
}

std::string EncodeFile(const std::string& payload, int64_t position) {
  std::string out;
  out.reserve(kHeaderBytes + payload.size());
  PutLe(kFileMagic, 4, &out);
  PutLe(kFileVersion, 4, &out);
  PutLe(static_cast<uint64_t>(position), 8, &out);
  PutLe(payload.size(), 4, &out);
  PutLe(Crc32(payload), 4, &out);
  out += payload;
  return out;
}

// The payload and position of a spool file's bytes; DATA_LOSS saying why not.
absl::StatusOr<std::pair<std::string, int64_t>> DecodeFile(std::string_view bytes) {
  if (bytes.size() < kHeaderBytes) {
    return absl::DataLossError(absl::StrCat(bytes.size(), " bytes, shorter than the header"));
  }
  if (GetLe(bytes, 0, 4) != kFileMagic || GetLe(bytes, 4, 4) != kFileVersion) {
    return absl::DataLossError("not a version-1 spool file");
  }
  const uint64_t length = GetLe(bytes, 16, 4);
  if (bytes.size() != kHeaderBytes + length) {
    return absl::DataLossError(
        absl::StrCat(bytes.size(), " bytes, the header says ", kHeaderBytes + length));
  }
  const std::string_view payload = bytes.substr(kHeaderBytes);
  if (Crc32(payload) != GetLe(bytes, 20, 4)) return absl::DataLossError("checksum mismatch");
  return std::make_pair(std::string(payload), static_cast<int64_t>(GetLe(bytes, 8, 8)));
}

std::string ReadWhole(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream data;
  data << in.rdbuf();
  return data.str();
}

}  // namespace locus::bridge::internal
