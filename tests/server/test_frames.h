#ifndef LOCUS_TESTS_SERVER_TEST_FRAMES_H_
#define LOCUS_TESTS_SERVER_TEST_FRAMES_H_

// Hand-built frames for the server tests: a scanner on a robot looking down
// at a flat, horizontal ground plane, ray-cast analytically, so the true
// elevation of every cell is known.

#include <cstdint>
#include <string>

#include "Eigen/Core"
#include "core/range_frame.h"
#include "locus/v1/frame.pb.h"

namespace locus::server::testing {

struct PlaneFrameOptions {
  std::string source_id = "test-scanner";
  uint64_t frame_id = 1;
  int64_t acquired_ns = 1'000'000'000;
  // The body's position (world, metres) and heading (radians about z).
  Eigen::Vector3d body_position_m = Eigen::Vector3d(0.0, 0.0, 1.0);
  double body_yaw_rad = 0.0;
  // World z of the ground plane.
  double ground_z_m = 0.0;
  // Image size (small, to keep tests fast); 60 x 60 degree field of view.
  int rows = 64;
  int cols = 64;
};

// The sensor sits 1.5 m above the body origin, 0.5 m forward, pitched
// 0.8 rad down: with the body 1 m up it sees the ground from about 1.1 m to
// 9 m ahead of the body, 30 degrees either side.
core::Pose3 TestSensorInBody();

// A consistent frame of the plane; pixels that miss it (or lie beyond the
// ambiguity interval) have reflectance 0.
core::RangeFrame MakePlaneFrame(const PlaneFrameOptions& options = {});

// The same, on the wire.
v1::Frame MakePlaneFrameProto(const PlaneFrameOptions& options = {});

}  // namespace locus::server::testing

#endif  // LOCUS_TESTS_SERVER_TEST_FRAMES_H_
