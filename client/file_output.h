#ifndef LOCUS_CLIENT_FILE_OUTPUT_H_
#define LOCUS_CLIENT_FILE_OUTPUT_H_

#include <cstddef>
#include <string>

#include "absl/status/status.h"

namespace locus::client {

// Writes `size` bytes to `path`, replacing it; FAILED_PRECONDITION naming
// the path when it cannot be opened or written.
absl::Status WriteFileBytes(const std::string& path, const char* data, std::size_t size);

}  // namespace locus::client

#endif  // LOCUS_CLIENT_FILE_OUTPUT_H_
