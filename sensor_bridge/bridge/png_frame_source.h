#ifndef LOCUS_SENSOR_BRIDGE_BRIDGE_PNG_FRAME_SOURCE_H_
#define LOCUS_SENSOR_BRIDGE_BRIDGE_PNG_FRAME_SOURCE_H_

// `--source png --dir DIR`: a directory of 16-bit PNG range and reflectance
// images with a pose file (png_dataset.h), frame after frame in the file's
// order, as fast as the server acks them.

#include <fstream>
#include <memory>
#include <optional>
#include <string>

#include "absl/status/statusor.h"
#include "sensor_bridge/bridge/frame_source.h"

namespace locus::bridge {

// "png-<DIR's last folder name>", characters a source id cannot hold
// replaced by '_'.
std::string DefaultPngSourceId(const std::string& dir);

class PngFrameSource : public FrameSource {
 public:
  // Opens DIR/frames.csv and checks its header: NOT_FOUND when there is
  // none; INVALID_ARGUMENT naming the first column that differs from
  // PngDatasetColumns() and the leg columns. An empty `source_id` is
  // DefaultPngSourceId(dir); a bad one is INVALID_ARGUMENT naming
  // --source-id.
  static absl::StatusOr<std::unique_ptr<PngFrameSource>> Open(const std::string& dir,
                                                              std::string source_id);

  absl::StatusOr<std::optional<core::RangeFrame>> Next() override;
  // The next line's frame (ParsePngDatasetLine's errors, naming the file
  // and line), nullopt after the last line; blank lines are skipped.
  absl::StatusOr<std::optional<v1::Frame>> NextToSend() override;

 private:
  PngFrameSource(std::string dir, std::string source_id, int legs, std::ifstream csv);

  std::string dir_;
  std::string source_id_;
  int legs_;
  std::ifstream csv_;
  int line_number_ = 1;  // the header's
};

}  // namespace locus::bridge

#endif  // LOCUS_SENSOR_BRIDGE_BRIDGE_PNG_FRAME_SOURCE_H_
