#include "storage/internal/byte_reading.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>

#include "absl/strings/str_cat.h"
#include "storage/internal/record_format.h"

namespace locus::storage::internal {

absl::StatusOr<std::string> ReadWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const std::string message = absl::StrCat(path, ": cannot open: ", std::strerror(errno));
    return errno == ENOENT ? absl::NotFoundError(message) : absl::UnavailableError(message);
  }
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return absl::UnavailableError(absl::StrCat(path, ": read error"));
  return bytes;
}

absl::StatusOr<std::string> ReadFileRegion(const std::string& path, uint64_t offset,
                                           uint64_t bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    return absl::UnavailableError(absl::StrCat(path, ": cannot open: ", std::strerror(errno)));
  in.seekg(static_cast<std::streamoff>(offset));
  std::string out(bytes, '\0');
  in.read(out.data(), static_cast<std::streamsize>(bytes));
  if (static_cast<uint64_t>(in.gcount()) != bytes) {
    return absl::DataLossError(
        absl::StrCat(path, ": ", bytes, " bytes at offset ", offset, " are past its end"));
  }
  return out;
}

std::string DescribeStoredKey(std::string_view key) {
  for (const auto& [tag, part] : {std::pair{kRecordTag, "record"}, std::pair{kIndexTag, "index"}}) {
    if (absl::StatusOr<FrameKey> frame = ParseKey(key, tag); frame.ok()) {
      return absl::StrCat("frame ", KeyForMessage(*frame), " (", part, ")");
    }
  }
  return absl::StrCat("a key of ", key.size(), " bytes");
}

}  // namespace locus::storage::internal
