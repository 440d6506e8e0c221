#ifndef LOCUS_SENSOR_BRIDGE_SIM_SLOPE_BREAKS_H_
#define LOCUS_SENSOR_BRIDGE_SIM_SLOPE_BREAKS_H_

#include <cstdint>

#include "sensor_bridge/sim/height_field.h"

namespace locus::sim {

// Terrains whose slope breaks without a step (issue 12): the ground stays
// one continuous surface across every crease, so a map that calls it
// OCCLUDED there mistakes a change of slope for an occluding edge. Both
// span x in [-5, 45], y in [-15, 15] (the scenarios' extent) on a 5 cm grid,
// bilinear between samples; the default walk starts at the origin heading +x.

// Ridges and valleys: the sum of two triangle waves (creases at their crests
// and troughs) of 3-6 m wavelength, crossing the walk at 20-70 degrees,
// flanks of 22-32 degrees; their sum folds the ground into facets whose
// slopes break by up to about 90 degrees, and the steeper ridges hide the
// ground behind them too. A function of `seed` alone.
HeightField MakeCreaseField(uint64_t seed);

// A slope climbing +x from x = 3 m in terraces: treads 1.2 m deep rising
// 3 degrees, risers 0.3 m high at 60 degrees, both breaks of slope sharp;
// flat before x = 3 m. Looking uphill the walk sees every riser face on
// and every tread at grazing incidence.
HeightField MakeTerracedSlope();

}  // namespace locus::sim

#endif  // LOCUS_SENSOR_BRIDGE_SIM_SLOPE_BREAKS_H_
