#include "sensor_bridge/bridge/frame_spool.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "program/logging.h"
#include "sensor_bridge/bridge/internal/spool_files.h"

namespace locus::bridge {
namespace {

namespace fs = std::filesystem;
using internal::DecodeFile;
using internal::EncodeFile;
using internal::Errno;
using internal::kHeaderBytes;
using internal::ReadWhole;
using internal::ReplaceDurably;

constexpr char kStateName[] = "LOCUS-SPOOL";
constexpr char kStateMagic[] = "LOCUS-SPOOL 1";
std::string FrameKey(const v1::Frame& frame) {
  return absl::StrCat(frame.source_id(), "/", frame.frame_id());
}

}  // namespace

absl::StatusOr<std::unique_ptr<FrameSpool>> FrameSpool::Open(const SpoolOptions& options) {
  if (options.max_bytes <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("--spool-mb: must be > 0, got ", options.max_bytes, " bytes"));
  }
  if (options.source_key.find('\n') != std::string::npos) {
    return absl::InvalidArgumentError("spool source key: must not hold a newline");
  }
  std::unique_ptr<FrameSpool> spool(new FrameSpool(options));
  if (spool->on_disk()) {
    if (absl::Status loaded = spool->Load(); !loaded.ok()) return loaded;
  }
  return spool;
}

FrameSpool::FrameSpool(SpoolOptions options) : options_(std::move(options)) {}

FrameSpool::~FrameSpool() { SaveState().IgnoreError(); }

std::string FrameSpool::FramePath(uint64_t seq, const char* suffix) const {
  return absl::StrFormat("%s/frames/%016x.%s", options_.dir, seq, suffix);
}

absl::Status FrameSpool::Load() {
  const fs::path dir(options_.dir);
  std::error_code error;
  fs::create_directories(dir / "frames", error);
  if (error) {
    return absl::FailedPreconditionError(
        absl::StrCat("--spool: cannot create ", (dir / "frames").string(), ": ", error.message()));
  }
  std::string state_key;
  uint64_t first_seq = 1;
  int64_t position = 0;
  if (absl::Status loaded = LoadState(&state_key, &first_seq, &position); !loaded.ok()) {
    return loaded;
  }
  LoadFrames();
  if (state_key == options_.source_key) {
    first_seq_ = first_seq;
    for (const Slot& slot : slots_) {
      if (slot.seq >= first_seq_) position = std::max(position, slot.position + 1);
    }
  } else {
    // Another source: it starts over, after the frames already here.
    first_seq_ = next_seq_;
    position = 0;
  }
  next_position_ = resume_position_ = position;
  counters_.resumed = counters_.waiting = static_cast<int64_t>(slots_.size());
  for (const Slot& slot : slots_) counters_.bytes += slot.bytes;
  std::lock_guard<std::mutex> lock(mutex_);
  return SaveStateLocked();
}

absl::Status FrameSpool::LoadState(std::string* key, uint64_t* first_seq, int64_t* position) {
  const std::string state_path = absl::StrCat(options_.dir, "/", kStateName);
  if (!fs::exists(state_path)) return absl::OkStatus();
  std::istringstream in(ReadWhole(state_path));
  std::string line;
  if (!std::getline(in, line) || line != kStateMagic) {
    return absl::FailedPreconditionError(absl::StrCat(
        "--spool: ", state_path, ": not a spool state (expected \"", kStateMagic, "\" first)"));
  }
  std::vector<uint64_t> removed;
  bool has_taken = false;
  SpoolTotals& totals = counters_.totals;
  while (std::getline(in, line)) {
    const std::size_t space = line.find(' ');
    const std::string field = line.substr(0, space);
    const std::string value = space == std::string::npos ? "" : line.substr(space + 1);
    int64_t number = 0;
    if (field == "source") {
      *key = value;
      continue;
    }
    if (!absl::SimpleAtoi(value, &number) || number < 0) {
      return absl::FailedPreconditionError(
          absl::StrCat("--spool: ", state_path, ": bad line \"", line, "\""));
    }
    const uint64_t seq = static_cast<uint64_t>(number);
    if (field == "first_seq") *first_seq = seq;
    if (field == "next_position") *position = number;
    if (field == "next_seq") next_seq_ = std::max<uint64_t>(next_seq_, seq);
    if (field == "taken_through") taken_through_ = seq;
    if (field == "removed") removed.push_back(seq);
    if (field == "taken") {
      totals.taken = number;
      has_taken = true;
    }
    if (field == "acked") totals.acked = number;
    if (field == "duplicates") totals.duplicates = number;
    if (field == "dropped") totals.dropped = number;
    if (field == "refused") totals.refused = number;
  }
  // A state from before the totals were kept: they start from what it had.
  if (!has_taken) taken_through_ = 0;
  // The frames the state counts gone whose files a crash left behind.
  return UnlinkFiles(removed);
}

void FrameSpool::LoadFrames() {
  // Torn writes (.tmp) go, damaged files are set aside.
  const fs::path frames = fs::path(options_.dir) / "frames";
  std::error_code error;
  SpoolTotals& totals = counters_.totals;
  uint64_t newest = taken_through_;
  // Listed first: a file renamed .damaged below must not be met again.
  std::vector<fs::path> files;
  for (const fs::directory_entry& entry : fs::directory_iterator(frames, error)) {
    files.push_back(entry.path());
  }
  for (const fs::path& file : files) {
    const std::string path = file.string();
    const std::string extension = file.extension().string();
    uint64_t seq = 0;
    if (extension == ".tmp") {
      fs::remove(file, error);
      continue;
    }
    if (!absl::SimpleHexAtoi(file.stem().string(), &seq)) continue;
    if (extension == ".damaged") {
      ++totals.damaged;
      next_seq_ = std::max(next_seq_, seq + 1);
      continue;
    }
    if (extension != ".frame") continue;
    next_seq_ = std::max(next_seq_, seq + 1);
    // Spooled, but the state written after it never was.
    if (seq > taken_through_) ++totals.taken;
    newest = std::max(newest, seq);
    absl::StatusOr<std::pair<std::string, int64_t>> decoded = DecodeFile(ReadWhole(path));
    v1::Frame frame;
    if (decoded.ok() && !frame.ParseFromString(decoded->first)) {
      decoded = absl::DataLossError("the payload is not a locus.v1.Frame");
    }
    if (!decoded.ok()) {
      ++counters_.damaged;
      ++totals.damaged;
      fs::rename(file, FramePath(seq, "damaged"), error);
      program::Log(
          program::LogLevel::kError, "spool_damaged",
          {{"file", path},
           {"message", absl::StrCat("SPOOL: ", path, " is damaged (", decoded.status().message(),
                                    "); set aside, not sent")}});
      continue;
    }
    Slot slot;
    slot.seq = seq;
    slot.position = decoded->second;
    slot.bytes = static_cast<int64_t>(kHeaderBytes + decoded->first.size());
    slot.key = FrameKey(frame);
    slots_.push_back(std::move(slot));
  }
  std::sort(slots_.begin(), slots_.end(),
            [](const Slot& a, const Slot& b) { return a.seq < b.seq; });
  taken_through_ = newest;
  if (totals.taken < totals.acked + totals.refused + totals.dropped + totals.damaged +
                         static_cast<int64_t>(slots_.size())) {
    // A state from before the totals were kept.
    totals.taken = totals.acked + totals.refused + totals.dropped + totals.damaged +
                   static_cast<int64_t>(slots_.size());
  }
}

absl::Status FrameSpool::SaveState() {
  std::lock_guard<std::mutex> lock(mutex_);
  return SaveStateLocked();
}

absl::Status FrameSpool::SaveStateLocked(const std::vector<uint64_t>& removed) {
  if (!on_disk()) return absl::OkStatus();
  const SpoolTotals& t = counters_.totals;
  std::string state = absl::StrCat(
      kStateMagic, "\nsource ", options_.source_key, "\nfirst_seq ", first_seq_, "\nnext_position ",
      next_position_, "\nnext_seq ", next_seq_, "\ntaken ", t.taken, "\ntaken_through ",
      taken_through_, "\nacked ", t.acked, "\nduplicates ", t.duplicates, "\ndropped ", t.dropped,
      "\nrefused ", t.refused, "\n");
  for (const uint64_t seq : removed) absl::StrAppend(&state, "removed ", seq, "\n");
  const std::string path = absl::StrCat(options_.dir, "/", kStateName);
  return ReplaceDurably(path + ".tmp", path, state);
}

absl::Status FrameSpool::UnlinkFiles(const std::vector<uint64_t>& seqs) const {
  absl::Status status;
  for (const uint64_t seq : seqs) {
    const std::string path = FramePath(seq, "frame");
    if (::unlink(path.c_str()) != 0 && errno != ENOENT) status = Errno("removing", path);
  }
  return status;
}

std::vector<std::string> FrameSpool::MakeRoomLocked(int64_t bytes, std::vector<uint64_t>* seqs) {
  std::vector<std::string> dropped;
  auto it = slots_.begin();
  while (it != slots_.end() && counters_.bytes + bytes > options_.max_bytes) {
    if (it->sending) {
      ++it;
      continue;
    }
    dropped.push_back(it->key);
    seqs->push_back(it->seq);
    ++counters_.dropped;
    ++counters_.totals.dropped;
    counters_.bytes -= it->bytes;
    --counters_.waiting;
    it = slots_.erase(it);
  }
  return dropped;
}

absl::Status FrameSpool::LeaveLocked(std::deque<Slot>::iterator slot, int64_t* totals_field) {
  ++*totals_field;
  // Counted gone first: a crash before the unlink leaves a file the next
  // Open removes, not a frame sent again or counted twice.
  if (absl::Status saved = SaveStateLocked({slot->seq}); !saved.ok()) {
    --*totals_field;
    return saved;
  }
  absl::Status unlinked = on_disk() ? UnlinkFiles({slot->seq}) : absl::OkStatus();
  counters_.bytes -= slot->bytes;
  --counters_.waiting;
  slots_.erase(slot);
  return unlinked;
}

absl::StatusOr<std::vector<std::string>> FrameSpool::Append(const v1::Frame& frame,
                                                            int64_t position) {
  std::string payload = frame.SerializeAsString();
  const int64_t bytes = static_cast<int64_t>(kHeaderBytes + payload.size());
  if (bytes > options_.max_bytes) {
    return absl::InvalidArgumentError(absl::StrCat("--spool-mb: the spool (", options_.max_bytes,
                                                   " bytes) cannot hold frame ", FrameKey(frame),
                                                   " of ", bytes, " bytes"));
  }
  uint64_t seq = 0;
  std::vector<std::string> dropped;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    seq = next_seq_++;
    std::vector<uint64_t> victims;
    dropped = MakeRoomLocked(bytes, &victims);
    if (!victims.empty()) {
      // As LeaveLocked: the drops counted before their files go.
      if (absl::Status saved = SaveStateLocked(victims); !saved.ok()) return saved;
      UnlinkFiles(victims).IgnoreError();  // the next Open removes what is left
    }
  }
  // The file is written outside the lock: the sender goes on meanwhile.
  if (on_disk()) {
    absl::Status written = ReplaceDurably(FramePath(seq, "tmp"), FramePath(seq, "frame"),
                                          EncodeFile(payload, position));
    if (!written.ok()) return written;
    payload.clear();
  }
  std::lock_guard<std::mutex> lock(mutex_);
  slots_.push_back({.seq = seq,
                    .position = position,
                    .bytes = bytes,
                    .key = FrameKey(frame),
                    .payload = std::move(payload)});
  next_position_ = std::max(next_position_, position + 1);
  taken_through_ = seq;
  ++counters_.appended;
  ++counters_.totals.taken;
  ++counters_.waiting;
  counters_.bytes += bytes;
  absl::Status saved = SaveStateLocked();
  changed_.notify_all();
  if (!saved.ok()) return saved;
  return dropped;
}

absl::StatusOr<v1::Frame> FrameSpool::ReadFrame(const Slot& slot) const {
  v1::Frame frame;
  if (!on_disk()) {
    frame.ParseFromString(slot.payload);
    return frame;
  }
  const std::string path = FramePath(slot.seq, "frame");
  absl::StatusOr<std::pair<std::string, int64_t>> decoded = DecodeFile(ReadWhole(path));
  if (!decoded.ok()) {
    return absl::DataLossError(absl::StrCat(path, ": ", decoded.status().message()));
  }
  if (!frame.ParseFromString(decoded->first)) {
    return absl::DataLossError(absl::StrCat(path, ": the payload is not a locus.v1.Frame"));
  }
  return frame;
}

std::optional<SpoolEntry> FrameSpool::TakeNext() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    if (interrupted_) return std::nullopt;
    auto it = std::find_if(slots_.begin(), slots_.end(), [](const Slot& s) { return !s.sending; });
    if (it != slots_.end()) {
      absl::StatusOr<v1::Frame> frame = ReadFrame(*it);
      if (!frame.ok()) {
        // Damaged since it was written: never sent, said loudly, counted.
        program::Log(program::LogLevel::kError, "spool_damaged",
                     {{"message", absl::StrCat("SPOOL: ", frame.status().message(), "; dropped")}});
        // Set aside as at Open: the .damaged files are the damaged total.
        std::error_code error;
        fs::rename(FramePath(it->seq, "frame"), FramePath(it->seq, "damaged"), error);
        ++counters_.damaged;
        ++counters_.totals.damaged;
        counters_.bytes -= it->bytes;
        --counters_.waiting;
        slots_.erase(it);
        continue;
      }
      it->sending = true;
      return SpoolEntry{.seq = it->seq, .position = it->position, .frame = *std::move(frame)};
    }
    if (input_closed_ && slots_.empty()) return std::nullopt;
    changed_.wait(lock);
  }
}

absl::Status FrameSpool::Ack(uint64_t seq, bool duplicate) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it =
      std::find_if(slots_.begin(), slots_.end(), [seq](const Slot& s) { return s.seq == seq; });
  if (it == slots_.end()) return absl::NotFoundError(absl::StrCat("spool entry ", seq));
  const std::size_t before = slots_.size();
  if (duplicate) ++counters_.totals.duplicates;
  absl::Status left = LeaveLocked(it, &counters_.totals.acked);
  if (slots_.size() < before) {
    ++counters_.acked;
    if (duplicate) ++counters_.duplicates;
  } else if (duplicate) {
    --counters_.totals.duplicates;  // the state was not written: it stays
  }
  changed_.notify_all();
  return left;
}

absl::Status FrameSpool::Refuse(uint64_t seq) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it =
      std::find_if(slots_.begin(), slots_.end(), [seq](const Slot& s) { return s.seq == seq; });
  if (it == slots_.end()) return absl::NotFoundError(absl::StrCat("spool entry ", seq));
  const std::size_t before = slots_.size();
  absl::Status left = LeaveLocked(it, &counters_.totals.refused);
  if (slots_.size() < before) ++counters_.refused;
  changed_.notify_all();
  return left;
}

void FrameSpool::Release(uint64_t seq) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (Slot& slot : slots_) {
    if (slot.seq == seq) slot.sending = false;
  }
  changed_.notify_all();
}

void FrameSpool::CloseInput() {
  std::lock_guard<std::mutex> lock(mutex_);
  input_closed_ = true;
  changed_.notify_all();
}

void FrameSpool::Interrupt() {
  std::lock_guard<std::mutex> lock(mutex_);
  interrupted_ = true;
  changed_.notify_all();
}

SpoolCounters FrameSpool::counters() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return counters_;
}

}  // namespace locus::bridge
