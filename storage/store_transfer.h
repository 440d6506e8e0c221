#ifndef LOCUS_STORAGE_STORE_TRANSFER_H_
#define LOCUS_STORAGE_STORE_TRANSFER_H_

// Moving frames from one store to another (`locus-store export|import`: a
// rover's RocksDB store into the PostgreSQL database and back). Everything
// goes through the FrameStore interface, so a copy is as checked as a
// server's reads and writes: each record is read with Get (which checks its
// checksum and every section, DATA_LOSS otherwise), written with Put, and
// read back from the destination and compared. See storage/README.md.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "storage/frame_store.h"
#include "storage/store_salvage.h"

namespace locus::storage {

// What a copy did. Every listed frame is counted exactly once: copied,
// already present or failed.
struct StoreTransfer {
  uint64_t listed = 0;
  // Newly stored in the destination (and read back equal).
  uint64_t copied = 0;
  // The very same frame was already stored under its key there (a re-run):
  // left as it was.
  uint64_t already_present = 0;
  // Not copied, with why: a record that fails its checks in the source, a
  // key the destination holds another frame under, a write that failed.
  std::vector<FrameProblem> failed;
  bool ok() const { return failed.empty(); }
};

// How far a copy is: frames handled (copied, present or failed) of `listed`.
using TransferProgress = std::function<void(const StoreTransfer& so_far)>;

// The receive clock of a destination store: it answers the time the copy
// last set, so each copied frame keeps the receive time it had in the
// source (retention ages it as before the move). Copies share it.
class CopiedReceiveTime {
 public:
  CopiedReceiveTime() : received_ns_(std::make_shared<std::atomic<int64_t>>(0)) {}
  ReceiveClock clock() const {
    return [received_ns = received_ns_] { return received_ns->load(); };
  }
  void Set(int64_t received_ns) { *received_ns_ = received_ns; }

 private:
  std::shared_ptr<std::atomic<int64_t>> received_ns_;
};

// Copies every frame of `from` into `to`, oldest acquisition first, setting
// `stamp` (the clock `to` was opened with) to each frame's receive time
// before its Put. A frame that fails is recorded and skipped; the others are
// copied. `progress` (optional) is called after each frame. The error of
// listing `from` when it cannot be listed; one copy at a time per `stamp`.
absl::StatusOr<StoreTransfer> CopyFrames(const FrameStore& from, FrameStore& to,
                                         CopiedReceiveTime& stamp,
                                         const TransferProgress& progress = {});

// Opens the store `from_spec` and the store `to_spec` (OpenFrameStore's
// values: "rocksdb:DIR", "postgres:URI"; no retention, so nothing is
// reclaimed by the move) and copies `from` into `to`. The open's error,
// naming the store, when either cannot be opened.
absl::StatusOr<StoreTransfer> CopyStore(const std::string& from_spec, const std::string& to_spec,
                                        const TransferProgress& progress = {});

// "N frames: C copied, P already present, F failed", then a line per failed
// frame: "  failed SOURCE/ID: why".
std::string FormatStoreTransfer(const StoreTransfer& transfer);

}  // namespace locus::storage

#endif  // LOCUS_STORAGE_STORE_TRANSFER_H_
