// The PostgreSQL back end of SourceStateStore: the tables of
// storage/postgres_migrations/0002_source_state.sql, one transaction a
// change, notified to every replica in the same transaction. Doubles
// travel as 17-digit text, which PostgreSQL's float8 keeps bit for bit (NaN
// included).

#include "storage/postgres_source_state_store.h"

#include <optional>
#include <utility>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "core/status_macros.h"
#include "storage/internal/pg_change_feed.h"
#include "storage/internal/pg_connection.h"
#include "storage/internal/pg_migrations.h"

namespace locus::storage {
namespace {

using internal::PgDouble;
using internal::PgInt;
using internal::PgParam;
using internal::PgResult;
using internal::PgText;
using internal::PgUint;

constexpr char kUpsertState[] =
    "INSERT INTO locus_compensation (source_id, closed_loop, k_p, k_i, integral_error_m,"
    " delta_z_m, steps, last_step) VALUES ($1, $2, $3, $4, $5, $6, $7, $8)"
    " ON CONFLICT (source_id) DO UPDATE SET closed_loop = EXCLUDED.closed_loop,"
    " k_p = EXCLUDED.k_p, k_i = EXCLUDED.k_i, integral_error_m = EXCLUDED.integral_error_m,"
    " delta_z_m = EXCLUDED.delta_z_m, steps = EXCLUDED.steps, last_step = EXCLUDED.last_step";

std::vector<PgParam> StateParams(const std::string& source_id,
                                 const core::CompensationState& state) {
  return {PgText(source_id),
          PgText(state.closed_loop ? "true" : "false"),
          PgDouble(state.gains.proportional),
          PgDouble(state.gains.integral),
          PgDouble(state.integral_error_m),
          PgDouble(state.delta_z_m),
          PgUint(state.steps),
          PgUint(state.last_step)};
}

// " WHERE source_id = $1" and its parameter when reading one source.
std::string Where(const std::optional<std::string>& source_id) {
  return source_id ? " WHERE source_id = $1" : "";
}
std::vector<PgParam> Params(const std::optional<std::string>& source_id) {
  if (!source_id) return {};
  return {PgText(*source_id)};
}

// A text column as a number; DATA_LOSS naming the table otherwise.
template <typename T>
absl::Status Parse(const PgResult& rows, int row, int column, std::string_view table, T* value) {
  const absl::string_view text = internal::AsAbsl(rows.Value(row, column));
  bool parsed = false;
  if constexpr (std::is_same_v<T, double>) {
    parsed = absl::SimpleAtod(text, value);
  } else if constexpr (std::is_same_v<T, bool>) {
    parsed = text == "t" || text == "f";
    *value = text == "t";
  } else {
    parsed = absl::SimpleAtoi(text, value);
  }
  if (parsed) return absl::OkStatus();
  return absl::DataLossError(absl::StrCat(internal::AsAbsl(table), ": column ", column,
                                          " of a row is \"", text, "\", not a value of its type"));
}

class PostgresSourceStateStore final : public SourceStateStore {
 public:
  explicit PostgresSourceStateStore(const std::string& conninfo)
      : pool_(conninfo, "source state " + internal::PgDisplayName(conninfo), 2) {}

  absl::Status Open() {
    LOCUS_ASSIGN_OR_RETURN(internal::PgPool::Lease conn, pool_.Acquire());
    return internal::ApplyPgMigrations(*conn);
  }

  absl::StatusOr<std::map<std::string, core::CompensationState>> LoadCompensation() const override {
    return ReadCompensation(std::nullopt);
  }

  absl::StatusOr<std::optional<core::CompensationState>> LoadSourceCompensation(
      const std::string& source_id) const override {
    LOCUS_ASSIGN_OR_RETURN(auto states, ReadCompensation(source_id));
    if (states.empty()) return std::nullopt;
    return std::move(states.begin()->second);
  }

  absl::Status SaveStep(const std::string& source_id,
                        const core::CompensationState& state) override {
    return Write(source_id, [&](internal::PgConnection& conn) -> absl::Status {
      LOCUS_RETURN_IF_ERROR(
          conn.Exec(kUpsertState, StateParams(source_id, state), "saving the state").status());
      if (state.history.empty()) return absl::OkStatus();
      const core::CompensationStep& newest = state.history.back();
      LOCUS_RETURN_IF_ERROR(
          conn.Exec("INSERT INTO locus_compensation_history VALUES ($1, $2, $3, $4, $5, $6)"
                    " ON CONFLICT (source_id, step) DO UPDATE SET error_m = EXCLUDED.error_m,"
                    " delta_z_m = EXCLUDED.delta_z_m, closed_loop = EXCLUDED.closed_loop,"
                    " contacts = EXCLUDED.contacts",
                    {PgText(source_id), PgUint(newest.step), PgDouble(newest.error_m),
                     PgDouble(newest.delta_z_m), PgText(newest.closed_loop ? "true" : "false"),
                     PgUint(newest.contacts)},
                    "saving the step")
              .status());
      // The steps a full history no longer keeps.
      return conn
          .Exec("DELETE FROM locus_compensation_history WHERE source_id = $1 AND step < $2",
                {PgText(source_id), PgUint(state.history.front().step)}, "trimming the history")
          .status();
    });
  }

  absl::Status SaveConfiguration(const std::string& source_id, const core::CompensationState& state,
                                 bool history_cleared) override {
    return Write(source_id, [&](internal::PgConnection& conn) -> absl::Status {
      if (history_cleared) {
        LOCUS_RETURN_IF_ERROR(
            conn.Exec("DELETE FROM locus_compensation_history WHERE source_id = $1",
                      {PgText(source_id)}, "clearing the history")
                .status());
      }
      return conn.Exec(kUpsertState, StateParams(source_id, state), "saving the state").status();
    });
  }

  absl::StatusOr<std::map<std::string, core::SensorCalibration>> LoadCalibrations() const override {
    return ReadCalibrations(std::nullopt);
  }

  absl::StatusOr<std::optional<core::SensorCalibration>> LoadSourceCalibration(
      const std::string& source_id) const override {
    LOCUS_ASSIGN_OR_RETURN(auto calibrations, ReadCalibrations(source_id));
    if (calibrations.empty()) return std::nullopt;
    return std::move(calibrations.begin()->second);
  }

  absl::Status SaveCalibration(const std::string& source_id,
                               const core::SensorCalibration& calibration) override {
    std::vector<std::string> values;
    values.reserve(12);
    const Eigen::Matrix4d m = calibration.sensor_in_body.matrix();
    for (int i = 0; i < 12; ++i) values.push_back(PgDouble(m(i / 4, i % 4)).value);
    return Write(source_id, [&](internal::PgConnection& conn) {
      return conn
          .Exec(
              "INSERT INTO locus_calibration VALUES ($1, $2::float8[], $3, $4)"
              " ON CONFLICT (source_id) DO UPDATE SET sensor_in_body = EXCLUDED.sensor_in_body,"
              " accuracy_m = EXCLUDED.accuracy_m, fitted_ns = EXCLUDED.fitted_ns",
              {PgText(source_id), PgText(absl::StrCat("{", absl::StrJoin(values, ","), "}")),
               PgDouble(calibration.accuracy_m), PgInt(calibration.fitted_ns)},
              "saving the calibration")
          .status();
    });
  }

 private:
  // The source's change and its notification in one transaction: every
  // replica's change feed hears of it on COMMIT (and only then), and
  // re-reads the source.
  template <typename Body>
  absl::Status Write(const std::string& source_id, Body&& body) {
    LOCUS_ASSIGN_OR_RETURN(internal::PgPool::Lease conn, pool_.Acquire());
    return internal::InTransaction(*conn, [&]() -> absl::Status {
      LOCUS_RETURN_IF_ERROR(body(*conn));
      return conn
          ->Exec("SELECT pg_notify($1, $2)",
                 {PgText(internal::kPgSourceStateChannel), PgText(source_id)},
                 "notifying the replicas")
          .status();
    });
  }

  // Every source's controller, or only `source_id`'s.
  absl::StatusOr<std::map<std::string, core::CompensationState>> ReadCompensation(
      const std::optional<std::string>& source_id) const {
    LOCUS_ASSIGN_OR_RETURN(internal::PgPool::Lease conn, pool_.Acquire());
    LOCUS_ASSIGN_OR_RETURN(PgResult states,
                           conn->Exec(absl::StrCat("SELECT source_id, closed_loop, k_p, k_i,"
                                                   " integral_error_m, delta_z_m, steps, last_step"
                                                   " FROM locus_compensation",
                                                   Where(source_id)),
                                      Params(source_id), "reading locus_compensation"));
    std::map<std::string, core::CompensationState> out;
    for (int row = 0; row < states.rows(); ++row) {
      core::CompensationState& state = out[std::string(states.Value(row, 0))];
      constexpr std::string_view kTable = "locus_compensation";
      LOCUS_RETURN_IF_ERROR(Parse(states, row, 1, kTable, &state.closed_loop));
      LOCUS_RETURN_IF_ERROR(Parse(states, row, 2, kTable, &state.gains.proportional));
      LOCUS_RETURN_IF_ERROR(Parse(states, row, 3, kTable, &state.gains.integral));
      LOCUS_RETURN_IF_ERROR(Parse(states, row, 4, kTable, &state.integral_error_m));
      LOCUS_RETURN_IF_ERROR(Parse(states, row, 5, kTable, &state.delta_z_m));
      LOCUS_RETURN_IF_ERROR(Parse(states, row, 6, kTable, &state.steps));
      LOCUS_RETURN_IF_ERROR(Parse(states, row, 7, kTable, &state.last_step));
    }
    LOCUS_ASSIGN_OR_RETURN(
        PgResult steps,
        conn->Exec(absl::StrCat("SELECT source_id, step, error_m, delta_z_m, closed_loop, contacts"
                                " FROM locus_compensation_history",
                                Where(source_id), " ORDER BY source_id, step"),
                   Params(source_id), "reading locus_compensation_history"));
    for (int row = 0; row < steps.rows(); ++row) {
      core::CompensationStep step;
      constexpr std::string_view kTable = "locus_compensation_history";
      LOCUS_RETURN_IF_ERROR(Parse(steps, row, 1, kTable, &step.step));
      LOCUS_RETURN_IF_ERROR(Parse(steps, row, 2, kTable, &step.error_m));
      LOCUS_RETURN_IF_ERROR(Parse(steps, row, 3, kTable, &step.delta_z_m));
      LOCUS_RETURN_IF_ERROR(Parse(steps, row, 4, kTable, &step.closed_loop));
      LOCUS_RETURN_IF_ERROR(Parse(steps, row, 5, kTable, &step.contacts));
      out[std::string(steps.Value(row, 0))].history.push_back(step);
    }
    return out;
  }

  // Every source's calibration, or only `source_id`'s.
  absl::StatusOr<std::map<std::string, core::SensorCalibration>> ReadCalibrations(
      const std::optional<std::string>& source_id) const {
    LOCUS_ASSIGN_OR_RETURN(internal::PgPool::Lease conn, pool_.Acquire());
    LOCUS_ASSIGN_OR_RETURN(
        PgResult rows,
        conn->Exec(absl::StrCat("SELECT source_id, array_to_string(sensor_in_body, ','),"
                                " accuracy_m, fitted_ns FROM locus_calibration",
                                Where(source_id)),
                   Params(source_id), "reading locus_calibration"));
    std::map<std::string, core::SensorCalibration> out;
    constexpr std::string_view kTable = "locus_calibration";
    for (int row = 0; row < rows.rows(); ++row) {
      core::SensorCalibration& calibration = out[std::string(rows.Value(row, 0))];
      const std::vector<absl::string_view> values =
          absl::StrSplit(internal::AsAbsl(rows.Value(row, 1)), ',');
      if (values.size() != 12) {
        return absl::DataLossError(absl::StrCat(internal::AsAbsl(kTable), ": sensor_in_body holds ",
                                                values.size(), " values, not 12"));
      }
      Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
      for (int i = 0; i < 12; ++i) {
        if (!absl::SimpleAtod(values[i], &m(i / 4, i % 4))) {
          return absl::DataLossError(absl::StrCat(internal::AsAbsl(kTable),
                                                  ": sensor_in_body value \"", values[i],
                                                  "\" is not a number"));
        }
      }
      calibration.sensor_in_body.matrix() = m;
      LOCUS_RETURN_IF_ERROR(Parse(rows, row, 2, kTable, &calibration.accuracy_m));
      LOCUS_RETURN_IF_ERROR(Parse(rows, row, 3, kTable, &calibration.fitted_ns));
    }
    return out;
  }

  mutable internal::PgPool pool_;
};

}  // namespace

absl::StatusOr<std::unique_ptr<SourceStateStore>> OpenPostgresSourceStateStore(
    const std::string& conninfo) {
  auto store = std::make_unique<PostgresSourceStateStore>(conninfo);
  LOCUS_RETURN_IF_ERROR(store->Open());
  return store;
}

}  // namespace locus::storage
