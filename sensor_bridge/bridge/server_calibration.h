#ifndef LOCUS_SENSOR_BRIDGE_BRIDGE_SERVER_CALIBRATION_H_
#define LOCUS_SENSOR_BRIDGE_BRIDGE_SERVER_CALIBRATION_H_

// The scanner-to-body calibration the bridge tags new frames with. The
// server holds each source's (SetCalibration: locus-calibrate --apply); the
// bridge asks for it (GetCalibration) at the start and on each new stream
// (a reconnect: the server may have a newer one), and tags every frame it
// takes afterwards with it: sensor_in_body, and sensor_in_world = body_in_world
// * sensor_in_body. Frames taken before keep theirs, spooled ones included.
// Until the server has one (NOT_FOUND) or answers, the source's own stays:
// the simulator's mount, a scanner's --sensor-in-body.

#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "absl/status/status.h"
#include "client/terrain_map_client.h"
#include "core/calibration_fit.h"
#include "core/range_frame.h"
#include "sensor_bridge/bridge/frame_source.h"

namespace locus::bridge {

// Thread-safe: the delivery thread fetches, the acquisition thread tags.
class ServerCalibration {
 public:
  explicit ServerCalibration(std::string source_id) : source_id_(std::move(source_id)) {}

  const std::string& source_id() const { return source_id_; }

  // Asks the server for the source's calibration and uses it from now on;
  // NOT_FOUND: the source's own. Any other error keeps what was in use.
  // Returns the line saying which is in use when that changed, "" when not
  // (the operator hears of each change once).
  std::string Fetch(client::TerrainMapClient& client);

  // The frame with the calibration in use, when it is the server's.
  void Tag(core::RangeFrame& frame) const;

  // The server's calibration in use, if any.
  std::optional<core::SensorCalibration> in_use() const;

 private:
  const std::string source_id_;
  mutable std::mutex mutex_;
  std::optional<core::SensorCalibration> in_use_;  // guarded by mutex_
  std::string said_;                               // guarded by mutex_; the last line
};

// "the server's for ID (fitted 2026-12-24T19:00:00Z, accuracy 0.0110 m):
// x 0.5000 y 0.0000 z 1.5000 m, roll 0.0000 pitch 0.9599 yaw 0.0000 rad".
std::string DescribeCalibration(const std::string& source_id,
                                const core::SensorCalibration& calibration);

// A source whose frames are tagged with `calibration` (see above).
class CalibratedFrameSource : public FrameSource {
 public:
  // Both non-null.
  CalibratedFrameSource(std::unique_ptr<FrameSource> source,
                        std::shared_ptr<const ServerCalibration> calibration)
      : source_(std::move(source)), calibration_(std::move(calibration)) {}

  absl::StatusOr<std::optional<core::RangeFrame>> Next() override;
  absl::Status SkipFrames(int64_t frames) override { return source_->SkipFrames(frames); }

 private:
  std::unique_ptr<FrameSource> source_;
  std::shared_ptr<const ServerCalibration> calibration_;
};

}  // namespace locus::bridge

#endif  // LOCUS_SENSOR_BRIDGE_BRIDGE_SERVER_CALIBRATION_H_
