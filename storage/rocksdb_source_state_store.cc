// The RocksDB back end of SourceStateStore (storage/README.md, "Source
// state"): one small database, default column family,
//   's' source_id                         -> state  (version u32 = 1, fields)
//   'h' source_id '\0' step (u64 BE)      -> step   (version u32 = 1, fields)
//   'c' source_id                         -> calibration (version u32 = 1, fields)
// fixed-width little-endian; source ids never hold '\0'
// (core::ValidateSourceId). Every write is one synced WriteBatch.

#include <cstring>
#include <filesystem>
#include <string_view>
#include <system_error>
#include <utility>

#include "absl/strings/str_cat.h"
#include "rocksdb/db.h"
#include "rocksdb/options.h"
#include "rocksdb/write_batch.h"
#include "storage/internal/rocksdb_database.h"
#include "storage/source_state_store.h"

namespace locus::storage {
namespace {

constexpr uint32_t kValueVersion = 1;
constexpr char kStatePrefix = 's';
constexpr char kHistoryPrefix = 'h';
constexpr char kCalibrationPrefix = 'c';

class ValueWriter {
 public:
  template <typename T>
  ValueWriter& Put(T value) {
    char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));  // little-endian hosts only (x86-64, arm64)
    out_.append(bytes, sizeof(T));
    return *this;
  }
  std::string Take() { return std::move(out_); }

 private:
  std::string out_;
};

class ValueReader {
 public:
  explicit ValueReader(std::string_view in) : in_(in) {}
  template <typename T>
  bool Get(T* value) {
    if (in_.size() < sizeof(T)) return false;
    std::memcpy(value, in_.data(), sizeof(T));
    in_.remove_prefix(sizeof(T));
    return true;
  }
  bool done() const { return in_.empty(); }

 private:
  std::string_view in_;
};

std::string StateKey(const std::string& source_id) {
  return std::string(1, kStatePrefix) + source_id;
}

std::string HistoryPrefix(const std::string& source_id) {
  std::string key = std::string(1, kHistoryPrefix) + source_id;
  key.push_back('\0');
  return key;
}

std::string HistoryKey(const std::string& source_id, uint64_t step) {
  std::string key = HistoryPrefix(source_id);
  for (int shift = 56; shift >= 0; shift -= 8) key.push_back(static_cast<char>(step >> shift));
  return key;
}

std::string EncodeState(const core::CompensationState& state) {
  return ValueWriter()
      .Put(kValueVersion)
      .Put(static_cast<uint8_t>(state.closed_loop))
      .Put(state.gains.proportional)
      .Put(state.gains.integral)
      .Put(state.integral_error_m)
      .Put(state.delta_z_m)
      .Put(state.steps)
      .Put(state.last_step)
      .Take();
}

bool DecodeState(std::string_view value, core::CompensationState* state) {
  ValueReader in(value);
  uint32_t version = 0;
  uint8_t closed_loop = 0;
  const bool read = in.Get(&version) && version == kValueVersion && in.Get(&closed_loop) &&
                    in.Get(&state->gains.proportional) && in.Get(&state->gains.integral) &&
                    in.Get(&state->integral_error_m) && in.Get(&state->delta_z_m) &&
                    in.Get(&state->steps) && in.Get(&state->last_step) && in.done();
  state->closed_loop = closed_loop != 0;
  return read;
}

std::string EncodeStep(const core::CompensationStep& step) {
  return ValueWriter()
      .Put(kValueVersion)
      .Put(step.step)
      .Put(step.error_m)
      .Put(step.delta_z_m)
      .Put(static_cast<uint8_t>(step.closed_loop))
      .Put(step.contacts)
      .Take();
}

bool DecodeStep(std::string_view value, core::CompensationStep* step) {
  ValueReader in(value);
  uint32_t version = 0;
  uint8_t closed_loop = 0;
  const bool read = in.Get(&version) && version == kValueVersion && in.Get(&step->step) &&
                    in.Get(&step->error_m) && in.Get(&step->delta_z_m) && in.Get(&closed_loop) &&
                    in.Get(&step->contacts) && in.done();
  step->closed_loop = closed_loop != 0;
  return read;
}

// The pose as its 3 x 4 matrix, row-major: bit for bit what was stored.
std::string EncodeCalibration(const core::SensorCalibration& calibration) {
  ValueWriter out;
  out.Put(kValueVersion);
  const Eigen::Matrix<double, 3, 4> m = calibration.sensor_in_body.matrix().topRows<3>();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) out.Put(m(r, c));
  }
  return out.Put(calibration.accuracy_m).Put(calibration.fitted_ns).Take();
}

bool DecodeCalibration(std::string_view value, core::SensorCalibration* calibration) {
  ValueReader in(value);
  uint32_t version = 0;
  if (!in.Get(&version) || version != kValueVersion) return false;
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) {
      if (!in.Get(&m(r, c))) return false;
    }
  }
  calibration->sensor_in_body.matrix() = m;
  return in.Get(&calibration->accuracy_m) && in.Get(&calibration->fitted_ns) && in.done();
}

class RocksDbSourceStateStore final : public SourceStateStore {
 public:
  RocksDbSourceStateStore(std::unique_ptr<rocksdb::DB> db, std::string dir)
      : db_(std::move(db)), dir_(std::move(dir)) {}
  ~RocksDbSourceStateStore() override { db_->Close().PermitUncheckedError(); }

  absl::StatusOr<std::map<std::string, core::CompensationState>> LoadCompensation() const override {
    std::map<std::string, core::CompensationState> states;
    std::unique_ptr<rocksdb::Iterator> it(db_->NewIterator(rocksdb::ReadOptions()));
    for (it->SeekToFirst(); it->Valid(); it->Next()) {
      const std::string_view key(it->key().data(), it->key().size());
      const std::string_view value(it->value().data(), it->value().size());
      if (!key.empty() && key[0] == kStatePrefix) {
        if (!DecodeState(value, &states[std::string(key.substr(1))])) return Damaged(key);
      } else if (!key.empty() && key[0] == kHistoryPrefix && key.size() > 10 &&
                 key[key.size() - 9] == '\0') {
        core::CompensationStep step;
        if (!DecodeStep(value, &step)) return Damaged(key);
        states[std::string(key.substr(1, key.size() - 10))].history.push_back(step);
      } else if (!key.empty() && key[0] == kCalibrationPrefix) {
        continue;  // LoadCalibrations
      } else {
        return Damaged(key);
      }
    }
    if (!it->status().ok()) return internal::FromRocksDb(it->status(), Context("reading"));
    return states;
  }

  absl::Status SaveStep(const std::string& source_id,
                        const core::CompensationState& state) override {
    rocksdb::WriteBatch batch;
    batch.Put(StateKey(source_id), EncodeState(state));
    if (!state.history.empty()) {
      const core::CompensationStep& newest = state.history.back();
      batch.Put(HistoryKey(source_id, newest.step), EncodeStep(newest));
      // The step that just fell out of a full history, if any.
      if (state.history.size() == core::kMaxCompensationHistory) {
        batch.DeleteRange(HistoryPrefix(source_id),
                          HistoryKey(source_id, state.history.front().step));
      }
    }
    return Write(&batch);
  }

  absl::Status SaveConfiguration(const std::string& source_id, const core::CompensationState& state,
                                 bool history_cleared) override {
    rocksdb::WriteBatch batch;
    if (history_cleared) {
      std::string end = HistoryPrefix(source_id);
      end.back() = '\1';  // just past every key of the source's history
      batch.DeleteRange(HistoryPrefix(source_id), end);
    }
    batch.Put(StateKey(source_id), EncodeState(state));
    return Write(&batch);
  }

  absl::StatusOr<std::map<std::string, core::SensorCalibration>> LoadCalibrations() const override {
    std::map<std::string, core::SensorCalibration> calibrations;
    std::unique_ptr<rocksdb::Iterator> it(db_->NewIterator(rocksdb::ReadOptions()));
    const std::string prefix(1, kCalibrationPrefix);
    for (it->Seek(prefix); it->Valid() && it->key().starts_with(prefix); it->Next()) {
      const std::string_view key(it->key().data(), it->key().size());
      if (!DecodeCalibration(std::string_view(it->value().data(), it->value().size()),
                             &calibrations[std::string(key.substr(1))])) {
        return Damaged(key);
      }
    }
    if (!it->status().ok()) return internal::FromRocksDb(it->status(), Context("reading"));
    return calibrations;
  }

  absl::Status SaveCalibration(const std::string& source_id,
                               const core::SensorCalibration& calibration) override {
    rocksdb::WriteBatch batch;
    batch.Put(std::string(1, kCalibrationPrefix) + source_id, EncodeCalibration(calibration));
    return Write(&batch);
  }

 private:
  std::string Context(std::string_view what) const {
    return absl::StrCat("source state rocksdb:", dir_, ": ",
                        absl::string_view(what.data(), what.size()));
  }
  absl::Status Damaged(std::string_view key) const {
    return absl::DataLossError(
        Context(absl::StrCat("a damaged entry (key of ", key.size(), " bytes)")));
  }
  absl::Status Write(rocksdb::WriteBatch* batch) {
    rocksdb::WriteOptions options;
    options.sync = true;
    const rocksdb::Status status = db_->Write(options, batch);
    if (status.ok()) return absl::OkStatus();
    return internal::FromRocksDb(status, Context("writing"));
  }

  std::unique_ptr<rocksdb::DB> db_;
  const std::string dir_;
};

}  // namespace

absl::StatusOr<std::unique_ptr<SourceStateStore>> OpenRocksDbSourceStateStore(
    const std::string& dir) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) {
    return absl::UnavailableError(
        absl::StrCat("source state rocksdb:", dir, ": cannot create: ", error.message()));
  }
  rocksdb::Options options;
  options.create_if_missing = true;
  // A few bytes a step: small buffers, and the log bounded.
  options.write_buffer_size = std::size_t{1} << 20;
  options.max_total_wal_size = uint64_t{4} << 20;
  options.info_log = internal::StderrRocksDbLogger();  // none in `dir`: see its comment
  options.info_log_level = rocksdb::WARN_LEVEL;
  options.wal_recovery_mode = rocksdb::WALRecoveryMode::kTolerateCorruptedTailRecords;
  rocksdb::DB* raw = nullptr;
  const rocksdb::Status status = rocksdb::DB::Open(options, dir, &raw);
  if (!status.ok()) {
    return internal::FromRocksDb(status, absl::StrCat("source state rocksdb:", dir, ": opening"));
  }
  return std::unique_ptr<SourceStateStore>(
      new RocksDbSourceStateStore(std::unique_ptr<rocksdb::DB>(raw), dir));
}

}  // namespace locus::storage
