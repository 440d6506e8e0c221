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

namespace locus::bridge {

// The usage line's source part.
extern const char kSourceUsage[];

// The source the flags name, recording to --record's file when it is set.
// INVALID_ARGUMENT naming the flag for bad usage; the sources' own errors
// (a log that cannot be read: NOT_FOUND, DATA_LOSS) otherwise.
absl::StatusOr<std::unique_ptr<FrameSource>> MakeSourceFromFlags();

// The source and the settings its frames depend on, for the spool: a spool
// reopened with the same key resumes where the last run stopped.
std::string SourceKeyFromFlags();

// --source sim: the simulator's walk, whose walking system triggers each
// acquisition (other sources give frames as they come).
bool SourceIsSimulatedWalk();

}  // namespace locus::bridge

#endif  // LOCUS_SENSOR_BRIDGE_BRIDGE_SOURCE_FLAGS_H_
