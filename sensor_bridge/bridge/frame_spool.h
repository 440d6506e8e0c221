#ifndef LOCUS_SENSOR_BRIDGE_BRIDGE_FRAME_SPOOL_H_
#define LOCUS_SENSOR_BRIDGE_BRIDGE_FRAME_SPOOL_H_

// The bridge's spool: each acquired frame waits here, in acquisition order,
// until the server acks it (or refuses it for good). Bounded: when a new
// frame does not fit, the oldest frames not being sent are dropped, and
// counted.
//
// On disk (a directory) it survives the bridge's death, kill -9 included:
//   DIR/LOCUS-SPOOL             the state (text, below), replaced atomically
//   DIR/frames/<seq>.frame      one frame each, <seq> 16 hex digits
// A frame is written to <seq>.tmp, fsynced, renamed to <seq>.frame and the
// directory fsynced before Append returns: a crash leaves either the whole
// file or a .tmp, which the next Open deletes (a torn write is never read).
// Each file is [magic "LSP1" u32][version u32 = 1][source position i64]
// [payload bytes u32][crc32 of the payload u32][payload: a serialized
// locus.v1.Frame], little-endian; a file that fails these checks is renamed
// <seq>.damaged, counted and reported, and never sent.
//
// The state file:
//   LOCUS-SPOOL 1
//   source <key>          the source the positions are of (SpoolOptions)
//   first_seq <n>         the first entry of that source
//   next_position <n>     frames of that source taken so far
//   next_seq <n>
//   taken <n>             frames spooled, every run (the totals: SpoolTotals)
//   taken_through <seq>   the newest frame file `taken` counts
//   acked <n>             ... acked OK, every run
//   duplicates <n>        ... of which stored before
//   dropped <n>           ... dropped for room
//   refused <n>           ... refused for good
//   removed <seq> ...     the frame files these totals count as gone
// It is replaced (rename) after each frame spooled, and before each frame
// leaves (acked, refused, dropped): a frame's file is unlinked only once the
// state counts it gone and names it in `removed`, and Open unlinks any named
// file a crash left. On Open, frame files past taken_through (spooled, the
// state not yet rewritten) are counted taken, next_position is taken past
// every entry of the source, and the .damaged files are the damaged total.
// So whatever instant a kill -9 strikes, the totals add up:
//   taken = acked + refused + dropped + damaged + waiting,
// and a frame the server acked just before the crash, whose ack the state
// does not count yet, is re-sent and acked duplicate = true (the server is
// idempotent on (source_id, frame_id)), counted once.

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "locus/v1/frame.pb.h"

namespace locus::bridge {

struct SpoolOptions {
  // Empty: in memory only; its frames are lost when the bridge stops.
  std::string dir;
  // Bound on the frames' bytes (files on disk; payloads in memory).
  int64_t max_bytes = int64_t{256} << 20;
  // Names the source and its settings: a spool reopened with the same key
  // resumes the source's position; with another key the source starts
  // over (the frames already spooled are still sent). No newline.
  std::string source_key;
};

struct SpoolEntry {
  uint64_t seq = 0;
  int64_t position = 0;  // the frame's place in its source, 0 = the first
  v1::Frame frame;
};

// Every run of an on-disk spool (this run's alone in memory).
struct SpoolTotals {
  int64_t taken = 0;  // frames spooled
  int64_t acked = 0;
  int64_t duplicates = 0;  // of the acked, stored before
  int64_t refused = 0;
  int64_t dropped = 0;
  int64_t damaged = 0;  // files set aside unreadable (frames/*.damaged)
};

struct SpoolCounters {
  int64_t resumed = 0;     // frames found waiting when the spool was opened
  int64_t damaged = 0;     // files found unreadable then (set aside)
  int64_t appended = 0;    // frames added by this run
  int64_t acked = 0;       // frames this run delivered (acked OK)
  int64_t duplicates = 0;  // of which the server had stored before
  int64_t refused = 0;     // this run
  int64_t dropped = 0;     // this run, for room
  int64_t waiting = 0;     // frames now in the spool, the one being sent included
  int64_t bytes = 0;       // their size
  // taken = acked + refused + dropped + damaged + waiting, after any crash.
  SpoolTotals totals;
};

// Thread-safe: one thread appends, another takes, acks and refuses.
class FrameSpool {
 public:
  // Opens (creating it if need be) the spool. FAILED_PRECONDITION naming the
  // path when the directory cannot be made or its state file is malformed;
  // INVALID_ARGUMENT for max_bytes <= 0 or a key with a newline.
  static absl::StatusOr<std::unique_ptr<FrameSpool>> Open(const SpoolOptions& options);
  ~FrameSpool();

  bool on_disk() const { return !options_.dir.empty(); }
  // Frames of the source taken before this run: where the source resumes.
  int64_t resume_position() const { return resume_position_; }

  // Adds the frame taken at `position` of the source, durably when on disk.
  // Returns the frames dropped to make room for it ("source/id", oldest
  // first). INVALID_ARGUMENT when it alone exceeds max_bytes; the file
  // system's error (naming the path) when it cannot be written.
  absl::StatusOr<std::vector<std::string>> Append(const v1::Frame& frame, int64_t position);

  // Waits for the oldest frame not being sent and marks it being sent.
  // nullopt once CloseInput() was called and nothing waits, or after
  // Interrupt().
  std::optional<SpoolEntry> TakeNext();
  // The frame taken by TakeNext was acked OK: it leaves the spool.
  absl::Status Ack(uint64_t seq, bool duplicate);
  // ... was refused for good: it leaves the spool, counted.
  absl::Status Refuse(uint64_t seq);
  // ... was not delivered: it waits again, first in line.
  void Release(uint64_t seq);

  // No more Append; TakeNext returns nullopt once the spool is empty.
  void CloseInput();
  // TakeNext returns nullopt at once, now and later.
  void Interrupt();

  // Writes the state file now (a no-op in memory).
  absl::Status SaveState();
  SpoolCounters counters() const;

 private:
  struct Slot {
    uint64_t seq = 0;
    int64_t position = 0;
    int64_t bytes = 0;
    std::string key;      // "source/id", for messages
    std::string payload;  // in memory only
    bool sending = false;
  };

  explicit FrameSpool(SpoolOptions options);
  absl::Status Load();
  // Reads DIR/LOCUS-SPOOL when there is one; the files it names removed go.
  absl::Status LoadState(std::string* key, uint64_t* first_seq, int64_t* position);
  void LoadFrames();
  // The state as it stands, counting the frame files `removed` as gone.
  absl::Status SaveStateLocked(const std::vector<uint64_t>& removed = {});
  std::string FramePath(uint64_t seq, const char* suffix) const;
  absl::StatusOr<v1::Frame> ReadFrame(const Slot& slot) const;
  // Drops slots, oldest first, not being sent, until `bytes` more fit: their
  // keys; counted and out of slots_, their files (`*seqs`) still to unlink.
  std::vector<std::string> MakeRoomLocked(int64_t bytes, std::vector<uint64_t>* seqs);
  // Takes the slot out of the spool: its file too once the state counts it
  // gone (`*totals_field` + 1).
  absl::Status LeaveLocked(std::deque<Slot>::iterator slot, int64_t* totals_field);
  absl::Status UnlinkFiles(const std::vector<uint64_t>& seqs) const;

  const SpoolOptions options_;
  int64_t resume_position_ = 0;

  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Slot> slots_;  // by seq
  uint64_t next_seq_ = 1;
  uint64_t first_seq_ = 1;
  uint64_t taken_through_ = 0;  // the newest frame file totals.taken counts
  int64_t next_position_ = 0;
  SpoolCounters counters_;
  bool input_closed_ = false;
  bool interrupted_ = false;
};

}  // namespace locus::bridge

#endif  // LOCUS_SENSOR_BRIDGE_BRIDGE_FRAME_SPOOL_H_
