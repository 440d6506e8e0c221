#ifndef LOCUS_SERVER_PREPROCESS_CONFIG_H_
#define LOCUS_SERVER_PREPROCESS_CONFIG_H_

// The robot- and scanner-specific parts of preprocessing that come from
// configuration files: the exit-window coating table (--range_correction_file)
// and the leg geometry (--leg_geometry).

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/preprocessed_frame.h"
#include "core/preprocessing/leg_mask.h"

namespace locus::server {

// Leg geometry file, version 1 (text; '#' starts a comment, blank lines are
// ignored, fields are separated by spaces):
//   LOCUS-LEG-GEOMETRY 1
//   radius_m R            leg capsule radius, metres (0, 1]
//   margin_m M            optional, default 0.015, metres [0, 1]
//   margin_px P           optional, default 1, pixels [0, 100]
//   hip I X Y Z           one line per leg, I = 0..n-1 (n <= kMaxLegCount, none
//                         skipped) in the order of RobotState::legs: the hip
//                         in the body frame, metres. It applies to the legs
//                         of a frame that carry no geometry of their own.
inline constexpr char kLegGeometryMagic[] = "LOCUS-LEG-GEOMETRY 1";

// Parses a leg geometry file into leg-mask options with masking enabled.
// INVALID_ARGUMENT naming the file and line for a malformed file; NOT_FOUND
// when it cannot be opened.
absl::StatusOr<core::LegMaskOptions> LoadLegGeometryFile(const std::string& path);

// Sets `options` from the files (each empty: left as it is). Unlike
// core::LoadRangeCorrectionTable, a named coating file that does not exist
// is an error. Messages start with the flag's name (--range_correction_file,
// --leg_geometry).
absl::Status ApplyPreprocessConfigFiles(const std::string& range_correction_file,
                                        const std::string& leg_geometry_file,
                                        core::PreprocessOptions* options);

}  // namespace locus::server

#endif  // LOCUS_SERVER_PREPROCESS_CONFIG_H_
