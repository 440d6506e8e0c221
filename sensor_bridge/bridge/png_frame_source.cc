#include "sensor_bridge/bridge/png_frame_source.h"

#include <filesystem>
#include <utility>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "core/range_frame.h"
#include "sensor_bridge/bridge/png_dataset.h"

namespace locus::bridge {

std::string DefaultPngSourceId(const std::string& dir) {
  std::filesystem::path folder = std::filesystem::path(dir).lexically_normal();
  if (folder.filename().empty()) folder = folder.parent_path();  // "DIR/"
  return SourceIdFromName("png-", folder.filename().string());
}

absl::StatusOr<std::unique_ptr<PngFrameSource>> PngFrameSource::Open(const std::string& dir,
                                                                     std::string source_id) {
  if (source_id.empty()) source_id = DefaultPngSourceId(dir);
  if (absl::Status id = core::ValidateSourceId(source_id, "--source-id"); !id.ok()) return id;
  const std::string path = (std::filesystem::path(dir) / kPngDatasetPoseFile).string();
  std::ifstream csv(path);
  std::string header;
  if (!csv || !std::getline(csv, header)) {
    return absl::NotFoundError(absl::StrCat(path,
                                            ": no pose file (sensor_bridge/README.md, "
                                            "\"PNG directory import\")"));
  }
  absl::StripAsciiWhitespace(&header);
  const std::vector<std::string> columns = absl::StrSplit(header, ',');
  const std::vector<std::string>& fixed = PngDatasetColumns();
  for (std::size_t i = 0; i < fixed.size(); ++i) {
    if (i >= columns.size() || columns[i] != fixed[i]) {
      return absl::InvalidArgumentError(absl::StrCat(path, ":1: column ", i + 1, " must be ",
                                                     fixed[i], ", got \"",
                                                     i < columns.size() ? columns[i] : "", "\""));
    }
  }
  const int legs = static_cast<int>((columns.size() - fixed.size()) / 4);
  if (header != PngDatasetHeader(legs)) {
    return absl::InvalidArgumentError(absl::StrCat(
        path, ":1: after ", fixed.back(),
        " come four columns a leg: ", PngDatasetHeader(1).substr(PngDatasetHeader(0).size() + 1)));
  }
  return std::unique_ptr<PngFrameSource>(
      new PngFrameSource(dir, std::move(source_id), legs, std::move(csv)));
}

PngFrameSource::PngFrameSource(std::string dir, std::string source_id, int legs, std::ifstream csv)
    : dir_(std::move(dir)), source_id_(std::move(source_id)), legs_(legs), csv_(std::move(csv)) {}

absl::StatusOr<std::optional<core::RangeFrame>> PngFrameSource::Next() {
  return FrameFromWire(NextToSend());
}

absl::StatusOr<std::optional<v1::Frame>> PngFrameSource::NextToSend() {
  std::string line;
  while (std::getline(csv_, line)) {
    ++line_number_;
    if (absl::StripAsciiWhitespace(line).empty()) continue;
    absl::StatusOr<v1::Frame> frame = ParsePngDatasetLine(
        line, legs_, dir_,
        absl::StrCat((std::filesystem::path(dir_) / kPngDatasetPoseFile).string(), ":",
                     line_number_));
    if (!frame.ok()) return frame.status();
    frame->set_source_id(source_id_);
    return std::optional<v1::Frame>(*std::move(frame));
  }
  return std::optional<v1::Frame>();
}

}  // namespace locus::bridge
