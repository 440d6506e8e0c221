#ifndef LOCUS_SENSOR_BRIDGE_BRIDGE_BRIDGE_RUN_H_
#define LOCUS_SENSOR_BRIDGE_BRIDGE_BRIDGE_RUN_H_

// One run of the Perception Imaging Manager: an acquisition thread takes a
// frame from the source for each trigger request (or as the source gives
// them, free-running) and appends it to the spool; a delivery thread sends
// the spool's frames, oldest first, and removes each once acked. The two
// are decoupled by the spool: a server that is down or slow does not stop
// acquisition, only fills the spool (which then drops its oldest frames).

#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/status.h"
#include "sensor_bridge/bridge/acquisition_trigger.h"
#include "sensor_bridge/bridge/delivery_progress.h"
#include "sensor_bridge/bridge/frame_delivery.h"
#include "sensor_bridge/bridge/frame_source.h"
#include "sensor_bridge/bridge/frame_spool.h"

namespace locus::bridge {

struct BridgeRunOptions {
  // Take frames as the source gives them, without waiting for a trigger
  // request (a recorded log, a scanner that runs by itself).
  bool free_running = false;
  // After each frame acked or refused (may be empty).
  std::function<void(const FrameOutcome&)> on_frame;
  // When frames were dropped from a full spool to make room (may be empty).
  std::function<void(const std::vector<std::string>& dropped, const BridgeCounters&)> on_dropped;
};

class BridgeRun {
 public:
  // Non-owning; everything must outlive the run. The source resumes at the
  // spool's resume_position (FrameSource::SkipFrames).
  BridgeRun(FrameSource& source, FrameSpool& spool, FrameDeliverer& deliverer,
            AcquisitionTrigger& trigger, BridgeRunOptions options);
  ~BridgeRun();  // Stop(), Wait()

  // Starts both threads.
  void Start();
  // SIGTERM: acquisition ends, the delivery in progress is cancelled; the
  // frames not acked stay in the spool (on disk, for the next run).
  void Stop();
  // Until the source has ended (or failed, or its frame could not be
  // spooled) and the spool is empty, or Stop(), or a frame could not be
  // delivered within its tries: OK, or why the run stopped early. Stop() is
  // OK.
  absl::Status Wait();

  bool stopped_by_request() const { return stop_requested_.load(); }
  // Thread-safe.
  BridgeCounters counters() const;

 private:
  void AcquisitionLoop();
  void DeliveryLoop();
  // The first failure stops everything.
  void Fail(absl::Status status);
  // Takes one frame and spools it: its key, or why not.
  absl::StatusOr<std::string> AcquireOne(int64_t* position);

  FrameSource& source_;
  FrameSpool& spool_;
  FrameDeliverer& deliverer_;
  AcquisitionTrigger& trigger_;
  const BridgeRunOptions options_;

  std::atomic<bool> stop_requested_{false};
  std::atomic<int64_t> acquired_{0};
  std::atomic<int64_t> sent_{0};
  std::atomic<int64_t> retries_{0};
  std::atomic<bool> failed_{false};
  mutable std::mutex mutex_;
  absl::Status failure_;              // guarded by mutex_; stops both threads
  absl::Status acquisition_failure_;  // guarded by mutex_; the spool still drains
  bool source_ended_ = false;         // guarded by mutex_
  std::thread acquisition_;
  std::thread delivery_;
  bool joined_ = false;
};

}  // namespace locus::bridge

#endif  // LOCUS_SENSOR_BRIDGE_BRIDGE_BRIDGE_RUN_H_
