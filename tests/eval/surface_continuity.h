#ifndef LOCUS_TESTS_EVAL_SURFACE_CONTINUITY_H_
#define LOCUS_TESTS_EVAL_SURFACE_CONTINUITY_H_

// Ground truth for issue 12's breaks of slope: whether the four pixels
// around a point of the image see one continuous surface.

#include "core/pose.h"
#include "core/scanner_model.h"
#include "sensor_bridge/sim/height_field.h"

namespace locus::eval {

// True when the quad of pixels whose top-left is (row, col) sees one
// continuous surface of `terrain` from `sensor_in_world`: rays on a 4 x 4
// grid over the quad (its corners are the pixels' own rays) all hit within
// `max_range_m`, and the true range changes between neighbouring rays by no
// more than a surface seen at up to kMaxIncidenceRad can make it change
// (range x angle between the rays x tan(incidence)), plus 1 cm for the ray
// march. An occluding edge inside the quad makes the range jump; a crease
// only bends it.
bool QuadSeesOneSurface(const sim::HeightField& terrain, const core::ScannerModel& scanner,
                        const core::Pose3& sensor_in_world, int row, int col, double max_range_m);

// 80 degrees from the surface normal: grazing beyond that is as good as an
// edge.
inline constexpr double kMaxIncidenceRad = 1.3962634015954636;

}  // namespace locus::eval

#endif  // LOCUS_TESTS_EVAL_SURFACE_CONTINUITY_H_
