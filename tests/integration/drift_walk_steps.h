#ifndef LOCUS_TESTS_INTEGRATION_DRIFT_WALK_STEPS_H_
#define LOCUS_TESTS_INTEGRATION_DRIFT_WALK_STEPS_H_

// The robot's side of closed-loop compensation against a server process:
// each step of a simulated drift walk (sensor_bridge/sim/drift_walk.h)
// streams its frame and then reports the feet in ground contact, as the
// Perception Imaging Manager and the leg controller would.

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "client/frame_uploader.h"
#include "client/terrain_map_client.h"
#include "proto/conversions.h"
#include "sensor_bridge/sim/drift_walk.h"

namespace locus::testing {

// Takes the walk's next step: its frame stored (acked), then its feet
// reported. The server's reply to the report.
inline absl::StatusOr<v1::ReportFootContactsResponse> TakeDriftStep(
    sim::DriftWalk& walk, client::FrameUploader& uploader, client::TerrainMapClient& client,
    const std::string& source_id) {
  absl::StatusOr<v1::FrameAck> ack = uploader.SendAndWait(walk.NextFrame());
  if (!ack.ok()) return ack.status();
  v1::ReportFootContactsRequest request;
  request.set_source_id(source_id);
  request.set_step(walk.steps_taken());
  for (const Eigen::Vector3d& foot : walk.FeetInContact()) {
    v1::Vector3* position = request.add_contacts()->mutable_foot_in_world_m();
    position->set_x(foot.x());
    position->set_y(foot.y());
    position->set_z(foot.z());
  }
  return client.ReportFootContacts(request);
}

// Closed loop on or off for `source_id`.
inline absl::Status SetClosedLoop(client::TerrainMapClient& client, const std::string& source_id,
                                  bool closed) {
  v1::ConfigureCompensationRequest request;
  request.set_source_id(source_id);
  request.set_enabled(closed);
  return client.ConfigureCompensation(request).status();
}

}  // namespace locus::testing

#endif  // LOCUS_TESTS_INTEGRATION_DRIFT_WALK_STEPS_H_
