#include "client/file_output.h"

#include <fstream>
#include <vector>

#include "absl/strings/str_cat.h"
#include "opencv2/imgcodecs.hpp"

namespace locus::client {

absl::Status WriteFileBytes(const std::string& path, const char* data, std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return absl::FailedPreconditionError(absl::StrCat("cannot open \"", path, "\""));
  out.write(data, static_cast<std::streamsize>(size));
  out.close();
  if (!out) return absl::FailedPreconditionError(absl::StrCat("cannot write \"", path, "\""));
  return absl::OkStatus();
}

absl::Status WritePngFile(const cv::Mat& image, const std::string& path) {
  std::vector<uint8_t> png;
  try {
    if (!cv::imencode(".png", image, png)) return absl::InternalError("PNG encoding failed");
  } catch (const cv::Exception& e) {
    return absl::InternalError(absl::StrCat("PNG encoding failed: ", e.what()));
  }
  return WriteFileBytes(path, reinterpret_cast<const char*>(png.data()), png.size());
}

}  // namespace locus::client
