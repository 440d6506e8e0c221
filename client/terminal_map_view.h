#ifndef LOCUS_CLIENT_TERMINAL_MAP_VIEW_H_
#define LOCUS_CLIENT_TERMINAL_MAP_VIEW_H_

// An elevation map drawn in a terminal: 24-bit colour half blocks, two map
// rows per text line, for locus-console watch --terminal.

#include <string>

#include "absl/status/statusor.h"
#include "client/map_rendering.h"
#include "core/elevation_map.h"

namespace locus::client {

// Moves the cursor home and clears the screen, so a view redraws in place.
inline constexpr char kTerminalRedraw[] = "\x1b[H\x1b[2J";

// The map's cells in the PNG's colours (RenderCellColours), +y up, each text
// character one column wide and two map rows tall ("\u2580", the upper
// half in the foreground colour, the lower in the background); maps wider
// than `max_columns` are sampled down (nearest cell), keeping the aspect.
// Each line ends with a colour reset and a newline. Errors as
// RenderCellColours, and INVALID_ARGUMENT for max_columns < 1.
absl::StatusOr<std::string> TerminalMapView(const core::ElevationMap& map,
                                            const RenderOptions& options, int max_columns);

}  // namespace locus::client

#endif  // LOCUS_CLIENT_TERMINAL_MAP_VIEW_H_
