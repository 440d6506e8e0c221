#ifndef LOCUS_SENSOR_BRIDGE_BRIDGE_SOURCE_FLAGS_H_
#define LOCUS_SENSOR_BRIDGE_BRIDGE_SOURCE_FLAGS_H_

// locus-bridge's source flags (--source and each source's own, --record)
// and the factory that builds the source they name. Part of the
// locus-bridge program, not of locus_bridge_lib: the flags are the
// program's.

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "sensor_bridge/bridge/frame_source.h"
#include "sensor_bridge/bridge/server_calibration.h"

namespace locus::bridge {

// The usage line's source part.
extern const char kSourceUsage[];

// --calibration: the server's calibration for the source to tag its frames
// with (server_calibration.h), or nullptr when the frames keep their own
// (--calibration local; a log or a PNG data set, whose frames carry theirs).
// `*note` says which, for the operator. INVALID_ARGUMENT naming the flag.
absl::StatusOr<std::shared_ptr<ServerCalibration>> CalibrationFromFlags(std::string* note);

// The source the flags name, its frames tagged with `calibration` when it
// is not null, recording to --record's file when it is set (what is sent,
// calibration included). INVALID_ARGUMENT naming the flag for bad usage;
// the sources' own errors (a log that cannot be read: NOT_FOUND,
// DATA_LOSS) otherwise.
absl::StatusOr<std::unique_ptr<FrameSource>> MakeSourceFromFlags(
    std::shared_ptr<const ServerCalibration> calibration = nullptr);

// The source and the settings its frames depend on, for the spool: a spool
// reopened with the same key resumes where the last run stopped.
std::string SourceKeyFromFlags();

// --source sim: the simulator's walk, whose walking system triggers each
// acquisition (other sources give frames as they come).
bool SourceIsSimulatedWalk();

}  // namespace locus::bridge

#endif  // LOCUS_SENSOR_BRIDGE_BRIDGE_SOURCE_FLAGS_H_
