#ifndef LOCUS_SENSOR_BRIDGE_BRIDGE_FRAME_LOG_H_
#define LOCUS_SENSOR_BRIDGE_BRIDGE_FRAME_LOG_H_

// The bridge's frame log ("virtual images stored previously"): what
// `--record FILE` writes and `--source log --log FILE` replays.
//
//   header   8 bytes: magic "LCLG", format version u32 little-endian (1)
//   records  each: length (base-128 varint, protobuf's delimited form) then
//            that many bytes of a serialized locus.v1.Frame
//
// A log ends after its last whole record. sensor_bridge/README.md has the
// layout; protobuf's util::ParseDelimitedFromCodedStream reads the records.

#include <cstdint>
#include <fstream>
#include <memory>
#include <optional>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "locus/v1/frame.pb.h"

namespace locus::bridge {

inline constexpr char kFrameLogMagic[4] = {'L', 'C', 'L', 'G'};
inline constexpr uint32_t kFrameLogVersion = 1;
inline constexpr int kFrameLogHeaderBytes = 8;
// A record longer than this is damage, not a frame (a 4096 x 4096 frame's
// samples are 64 MiB).
inline constexpr uint64_t kMaxFrameLogRecordBytes = uint64_t{80} << 20;

// Appends frames to a new log. Not thread-safe.
class FrameLogWriter {
 public:
  // Creates (or truncates) `path` and writes the header; UNAVAILABLE naming
  // the file when it cannot be written.
  static absl::StatusOr<std::unique_ptr<FrameLogWriter>> Create(const std::string& path);

  // Appends one record and flushes it to the file, so a bridge that dies
  // leaves every frame it recorded readable. UNAVAILABLE on a write error.
  absl::Status Append(const v1::Frame& frame);

 private:
  FrameLogWriter(std::string path, std::ofstream out);
  std::string path_;
  std::ofstream out_;
};

// Reads a log written by FrameLogWriter. Not thread-safe.
class FrameLogReader {
 public:
  // NOT_FOUND when `path` cannot be opened; DATA_LOSS naming the file when
  // the header is not a frame log's; FAILED_PRECONDITION for another version.
  static absl::StatusOr<std::unique_ptr<FrameLogReader>> Open(const std::string& path);

  // The next frame, nullopt at the end of the file. DATA_LOSS naming the
  // file, the record's number and offset for a record cut short (a log whose
  // writer was killed mid-record), longer than kMaxFrameLogRecordBytes or
  // that does not parse.
  absl::StatusOr<std::optional<v1::Frame>> Next();

  int64_t records_read() const { return records_read_; }

 private:
  FrameLogReader(std::string path, std::ifstream in);
  std::string path_;
  std::ifstream in_;
  int64_t records_read_ = 0;
  uint64_t offset_ = kFrameLogHeaderBytes;
};

}  // namespace locus::bridge

#endif  // LOCUS_SENSOR_BRIDGE_BRIDGE_FRAME_LOG_H_
