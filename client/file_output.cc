#include "client/file_output.h"

#include <fstream>

#include "absl/strings/str_cat.h"

namespace locus::client {

absl::Status WriteFileBytes(const std::string& path, const char* data, std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return absl::FailedPreconditionError(absl::StrCat("cannot open \"", path, "\""));
  out.write(data, static_cast<std::streamsize>(size));
  out.close();
  if (!out) return absl::FailedPreconditionError(absl::StrCat("cannot write \"", path, "\""));
  return absl::OkStatus();
}

}  // namespace locus::client
