#include "sensor_bridge/bridge/frame_spool.h"

#include <fcntl.h>
#include <unistd.h>
#include <zlib.h>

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

namespace locus::bridge {
namespace {

namespace fs = std::filesystem;

constexpr char kStateName[] = "LOCUS-SPOOL";
constexpr char kStateMagic[] = "LOCUS-SPOOL 1";
constexpr uint32_t kFileMagic = 0x3150534C;  // "LSP1" read as a little-endian u32
constexpr uint32_t kFileVersion = 1;
constexpr std::size_t kHeaderBytes = 4 + 4 + 8 + 4 + 4;

absl::Status Errno(const std::string& what, const std::string& path) {
  return absl::FailedPreconditionError(absl::StrCat(what, " ", path, ": ", std::strerror(errno)));
}

// The whole of `data` in `path`, fsynced.
absl::Status WriteAndSync(const std::string& path, const std::string& data) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return Errno("creating", path);
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd, data.data() + done, data.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const absl::Status error = Errno("writing", path);
      ::close(fd);
      return error;
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    const absl::Status error = Errno("fsync of", path);
    ::close(fd);
    return error;
  }
  if (::close(fd) != 0) return Errno("closing", path);
  return absl::OkStatus();
}

absl::Status SyncDirectory(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return Errno("opening", dir);
  const int synced = ::fsync(fd);
  ::close(fd);
  if (synced != 0) return Errno("fsync of", dir);
  return absl::OkStatus();
}

// Writes `data` to `path` so that a crash leaves the old file or the new
// one, never a mix: a temporary file, fsynced, renamed over it, the
// directory fsynced.
absl::Status ReplaceDurably(const std::string& tmp, const std::string& path,
                            const std::string& data) {
  if (absl::Status written = WriteAndSync(tmp, data); !written.ok()) return written;
  if (::rename(tmp.c_str(), path.c_str()) != 0) return Errno("renaming to", path);
  return SyncDirectory(fs::path(path).parent_path().string());
}

void PutLe(uint64_t value, int bytes, std::string* out) {
  for (int i = 0; i < bytes; ++i) out->push_back(static_cast<char>((value >> (8 * i)) & 0xFF));
}

uint64_t GetLe(std::string_view bytes, std::size_t at, int count) {
  uint64_t value = 0;
  for (int i = count - 1; i >= 0; --i) value = (value << 8) | static_cast<uint8_t>(bytes[at + i]);
  return value;
}

uint32_t Crc32(std::string_view data) {
  return static_cast<uint32_t>(
      ::crc32(0L, reinterpret_cast<const Bytef*>(data.data()), static_cast<uInt>(data.size())));
}

std::string EncodeFile(const std::string& payload, int64_t position) {
  std::string out;
  out.reserve(kHeaderBytes + payload.size());
  PutLe(kFileMagic, 4, &out);
  PutLe(kFileVersion, 4, &out);
  PutLe(static_cast<uint64_t>(position), 8, &out);
  PutLe(payload.size(), 4, &out);
  PutLe(Crc32(payload), 4, &out);
  out += payload;
  return out;
}

// The payload and position of a spool file's bytes; DATA_LOSS saying why not.
absl::StatusOr<std::pair<std::string, int64_t>> DecodeFile(std::string_view bytes) {
  if (bytes.size() < kHeaderBytes) {
    return absl::DataLossError(absl::StrCat(bytes.size(), " bytes, shorter than the header"));
  }
  if (GetLe(bytes, 0, 4) != kFileMagic || GetLe(bytes, 4, 4) != kFileVersion) {
    return absl::DataLossError("not a version-1 spool file");
  }
  const uint64_t length = GetLe(bytes, 16, 4);
  if (bytes.size() != kHeaderBytes + length) {
    return absl::DataLossError(
        absl::StrCat(bytes.size(), " bytes, the header says ", kHeaderBytes + length));
  }
  const std::string_view payload = bytes.substr(kHeaderBytes);
  if (Crc32(payload) != GetLe(bytes, 20, 4)) return absl::DataLossError("checksum mismatch");
  return std::make_pair(std::string(payload), static_cast<int64_t>(GetLe(bytes, 8, 8)));
}

std::string ReadWhole(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream data;
  data << in.rdbuf();
  return data.str();
}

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
  // The state of the last run, if any.
  std::string state_key;
  uint64_t first_seq = 1;
  int64_t position = 0;
  const std::string state_path = (dir / kStateName).string();
  if (fs::exists(state_path)) {
    std::istringstream in(ReadWhole(state_path));
    std::string line;
    if (!std::getline(in, line) || line != kStateMagic) {
      return absl::FailedPreconditionError(absl::StrCat(
          "--spool: ", state_path, ": not a spool state (expected \"", kStateMagic, "\" first)"));
    }
    while (std::getline(in, line)) {
      const std::size_t space = line.find(' ');
      const std::string field = line.substr(0, space);
      const std::string value = space == std::string::npos ? "" : line.substr(space + 1);
      int64_t number = 0;
      if (field == "source") {
        state_key = value;
        continue;
      }
      if (!absl::SimpleAtoi(value, &number) || number < 0) {
        return absl::FailedPreconditionError(
            absl::StrCat("--spool: ", state_path, ": bad line \"", line, "\""));
      }
      if (field == "first_seq") first_seq = static_cast<uint64_t>(number);
      if (field == "next_position") position = number;
      if (field == "next_seq") next_seq_ = std::max<uint64_t>(next_seq_, number);
      if (field == "dropped") counters_.dropped_total = number;
      if (field == "refused") counters_.refused_total = number;
    }
  }
  // The frames: torn writes (.tmp) go, damaged files are set aside.
  for (const fs::directory_entry& entry : fs::directory_iterator(dir / "frames")) {
    const std::string name = entry.path().filename().string();
    const std::string path = entry.path().string();
    uint64_t seq = 0;
    if (entry.path().extension() == ".tmp") {
      fs::remove(entry.path(), error);
      continue;
    }
    if (entry.path().extension() != ".frame" ||
        !absl::SimpleHexAtoi(entry.path().stem().string(), &seq)) {
      continue;
    }
    absl::StatusOr<std::pair<std::string, int64_t>> decoded = DecodeFile(ReadWhole(path));
    v1::Frame frame;
    if (decoded.ok() && !frame.ParseFromString(decoded->first)) {
      decoded = absl::DataLossError("the payload is not a locus.v1.Frame");
    }
    if (!decoded.ok()) {
      ++counters_.damaged;
      fs::rename(entry.path(), FramePath(seq, "damaged"), error);
      std::fprintf(stderr, "locus-bridge: SPOOL: %s is damaged (%s); set aside, not sent\n",
                   path.c_str(), std::string(decoded.status().message()).c_str());
      continue;
    }
    Slot slot;
    slot.seq = seq;
    slot.position = decoded->second;
    slot.bytes = static_cast<int64_t>(kHeaderBytes + decoded->first.size());
    slot.key = FrameKey(frame);
    slots_.push_back(std::move(slot));
    next_seq_ = std::max(next_seq_, seq + 1);
  }
  std::sort(slots_.begin(), slots_.end(),
            [](const Slot& a, const Slot& b) { return a.seq < b.seq; });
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

absl::Status FrameSpool::SaveState() {
  std::lock_guard<std::mutex> lock(mutex_);
  return SaveStateLocked();
}

absl::Status FrameSpool::SaveStateLocked() {
  if (!on_disk()) return absl::OkStatus();
  const std::string state =
      absl::StrCat(kStateMagic, "\nsource ", options_.source_key, "\nfirst_seq ", first_seq_,
                   "\nnext_position ", next_position_, "\nnext_seq ", next_seq_, "\ndropped ",
                   counters_.dropped_total, "\nrefused ", counters_.refused_total, "\n");
  const std::string path = absl::StrCat(options_.dir, "/", kStateName);
  return ReplaceDurably(path + ".tmp", path, state);
}

std::vector<std::string> FrameSpool::MakeRoomLocked(int64_t bytes) {
  std::vector<std::string> dropped;
  std::size_t i = 0;
  while (i < slots_.size() && counters_.bytes + bytes > options_.max_bytes) {
    if (slots_[i].sending) {
      ++i;
      continue;
    }
    dropped.push_back(slots_[i].key);
    ++counters_.dropped;
    ++counters_.dropped_total;
    RemoveLocked(slots_.begin() + static_cast<std::ptrdiff_t>(i))
        .IgnoreError();  // a file left behind is only re-sent
  }
  return dropped;
}

absl::Status FrameSpool::RemoveLocked(std::deque<Slot>::iterator slot) {
  absl::Status status;
  if (on_disk()) {
    const std::string path = FramePath(slot->seq, "frame");
    if (::unlink(path.c_str()) != 0 && errno != ENOENT) status = Errno("removing", path);
  }
  counters_.bytes -= slot->bytes;
  --counters_.waiting;
  slots_.erase(slot);
  return status;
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
    dropped = MakeRoomLocked(bytes);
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
  ++counters_.appended;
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
        std::fprintf(stderr, "locus-bridge: SPOOL: %s; dropped\n",
                     std::string(frame.status().message()).c_str());
        ++counters_.damaged;
        RemoveLocked(it).IgnoreError();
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
  ++counters_.acked;
  if (duplicate) ++counters_.duplicates;
  absl::Status removed = RemoveLocked(it);
  changed_.notify_all();
  return removed;
}

absl::Status FrameSpool::Refuse(uint64_t seq) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it =
      std::find_if(slots_.begin(), slots_.end(), [seq](const Slot& s) { return s.seq == seq; });
  if (it == slots_.end()) return absl::NotFoundError(absl::StrCat("spool entry ", seq));
  ++counters_.refused;
  ++counters_.refused_total;
  // Counted first: a crash in between re-sends the frame (refused again)
  // rather than forgetting the refusal.
  absl::Status saved = SaveStateLocked();
  absl::Status removed = RemoveLocked(it);
  changed_.notify_all();
  return saved.ok() ? removed : saved;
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
