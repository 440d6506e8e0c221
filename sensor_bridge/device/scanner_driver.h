#ifndef LOCUS_SENSOR_BRIDGE_DEVICE_SCANNER_DRIVER_H_
#define LOCUS_SENSOR_BRIDGE_DEVICE_SCANNER_DRIVER_H_

// Real hardware behind one interface: the bridge's device source takes
// whole frames from a ScannerDriver and tags them. A driver for another
// scanner implements NextScan (tcp_scanner_driver.h is the one shipped).

#include "absl/status/statusor.h"
#include "sensor_bridge/device/raw_scan.h"

namespace locus::device {

class ScannerDriver {
 public:
  virtual ~ScannerDriver() = default;

  // Blocks until the scanner has delivered one whole frame, and returns it;
  // never part of one. A driver rides out what a scanner link does (a
  // dropped connection, a frame cut short, garbage) by itself, reporting
  // each; an error means it gives up (UNAVAILABLE: no frame for too long).
  virtual absl::StatusOr<RawScan> NextScan() = 0;
};

}  // namespace locus::device

#endif  // LOCUS_SENSOR_BRIDGE_DEVICE_SCANNER_DRIVER_H_
