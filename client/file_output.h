#ifndef LOCUS_CLIENT_FILE_OUTPUT_H_
#define LOCUS_CLIENT_FILE_OUTPUT_H_

#include <cstddef>
#include <string>

#include "absl/status/status.h"
#include "opencv2/core.hpp"

namespace locus::client {

// Writes `size` bytes to `path`, replacing it; FAILED_PRECONDITION naming
// the path when it cannot be opened or written.
absl::Status WriteFileBytes(const std::string& path, const char* data, std::size_t size);

// `image` encoded as PNG to `path`; INTERNAL when it does not encode.
absl::Status WritePngFile(const cv::Mat& image, const std::string& path);

}  // namespace locus::client

#endif  // LOCUS_CLIENT_FILE_OUTPUT_H_
