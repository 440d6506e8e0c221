#ifndef LOCUS_SENSOR_BRIDGE_DEVICE_TCP_SCANNER_DRIVER_H_
#define LOCUS_SENSOR_BRIDGE_DEVICE_TCP_SCANNER_DRIVER_H_

// A scanner whose acquisition unit serves raw frames (raw_scan_format.h)
// over TCP: the driver connects, reads frame after frame, and on a dropped
// connection, a frame cut short or a header that lies reports the problem,
// throws the partial frame away, and reconnects with exponential backoff.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "sensor_bridge/device/scanner_driver.h"

namespace locus::device {

struct TcpScannerOptions {
  std::string address;  // host:port of the acquisition unit
  // A connection attempt, and each of a frame's bytes once it has started,
  // must come within this; otherwise the link is taken for dead and
  // reconnected. Between frames the link may be silent for any time (a
  // scanner triggered at the end of each body move); TCP keepalive notices
  // a peer that is gone meanwhile.
  absl::Duration io_timeout = absl::Seconds(5);
  // Waits between reconnection attempts: initial_backoff doubling to
  // max_backoff.
  absl::Duration initial_backoff = absl::Milliseconds(100);
  absl::Duration max_backoff = absl::Seconds(2);
  // NextScan gives up (UNAVAILABLE with the last problem) after this long
  // without a whole frame; InfiniteDuration(): never, it reconnects on.
  absl::Duration give_up_after = absl::InfiniteDuration();
  // Told of every problem before the reconnect (may be empty): the cause and
  // the wait before the next attempt.
  std::function<void(const absl::Status& problem, absl::Duration wait)> on_problem;

  // OK when the address is host:port and the durations > 0 (finite but
  // give_up_after); INVALID_ARGUMENT naming the field otherwise.
  absl::Status Validate() const;
};

// Not thread-safe.
class TcpScannerDriver : public ScannerDriver {
 public:
  // Options must be valid (INVALID_ARGUMENT otherwise). Does not connect yet.
  static absl::StatusOr<std::unique_ptr<TcpScannerDriver>> Create(TcpScannerOptions options);
  ~TcpScannerDriver() override;

  absl::StatusOr<RawScan> NextScan() override;

  // Connections made, and partial frames thrown away, so far.
  int64_t connections() const { return connections_; }
  int64_t partial_frames_dropped() const { return partial_frames_dropped_; }

 private:
  explicit TcpScannerDriver(TcpScannerOptions options);
  absl::Status Connect();
  void Disconnect();
  // Waits until the next frame's first byte (or the peer's end) can be
  // read: DEADLINE_EXCEEDED at `give_up`.
  absl::Status AwaitFrame(absl::Time give_up);
  // Reads one whole frame from the open connection.
  absl::StatusOr<RawScan> ReadScan(absl::Time give_up);
  // Reads exactly `size` bytes into `out`; `so_far` counts the frame's
  // bytes read (the messages say where in the frame the link failed).
  absl::Status ReadExactly(std::size_t size, std::string& out, std::size_t& so_far);

  TcpScannerOptions options_;
  std::string host_;
  std::string port_;
  int fd_ = -1;
  int64_t connections_ = 0;
  int64_t partial_frames_dropped_ = 0;
};

}  // namespace locus::device

#endif  // LOCUS_SENSOR_BRIDGE_DEVICE_TCP_SCANNER_DRIVER_H_
