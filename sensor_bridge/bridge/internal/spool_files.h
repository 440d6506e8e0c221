#ifndef LOCUS_SENSOR_BRIDGE_BRIDGE_INTERNAL_SPOOL_FILES_H_
#define LOCUS_SENSOR_BRIDGE_BRIDGE_INTERNAL_SPOOL_FILES_H_

// The spool's files (frame_spool.h has the layout): durable replacement of
// a file, and a frame file's bytes.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace locus::bridge::internal {

// A frame file's header: magic, version, position, payload bytes, CRC-32.
inline constexpr std::size_t kHeaderBytes = 4 + 4 + 8 + 4 + 4;

// FAILED_PRECONDITION: "`what` `path`: " and errno's text.
absl::Status Errno(const std::string& what, const std::string& path);

// Writes `data` to `path` so that a crash leaves the old file or the new
// one, never a mix: `tmp` written and fsynced, renamed over `path`, the
// directory fsynced.
absl::Status ReplaceDurably(const std::string& tmp, const std::string& path,
                            const std::string& data);

// A frame file holding `payload` (a serialized locus.v1.Frame) taken at
// `position` of its source.
std::string EncodeFile(const std::string& payload, int64_t position);
// The payload and position of a frame file's bytes; DATA_LOSS saying why
// not (short, not version 1, a length or checksum that does not match).
absl::StatusOr<std::pair<std::string, int64_t>> DecodeFile(std::string_view bytes);

// The file's bytes, "" when it cannot be read.
std::string ReadWhole(const std::string& path);

}  // namespace locus::bridge::internal

#endif  // LOCUS_SENSOR_BRIDGE_BRIDGE_INTERNAL_SPOOL_FILES_H_
