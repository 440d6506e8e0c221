#ifndef LOCUS_STORAGE_INTERNAL_PG_CONNECTION_H_
#define LOCUS_STORAGE_INTERNAL_PG_CONNECTION_H_

// libpq, wrapped for the PostgreSQL stores: connections, a bounded pool of
// them, statements with parameters, and PostgreSQL errors as absl::Status.

#include <libpq-fe.h>

#include <condition_variable>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"

namespace locus::storage::internal {

// Abseil's string_view of Debian 12 is its own type, not std::string_view.
inline absl::string_view AsAbsl(std::string_view text) {
  return absl::string_view(text.data(), text.size());
}

// A statement's parameter: text (as PostgreSQL parses the type's literal),
// binary bytes (bytea), or NULL.
struct PgParam {
  std::string value;
  bool binary = false;
  bool null = false;
};
PgParam PgText(std::string value);
PgParam PgInt(int64_t value);
PgParam PgUint(uint64_t value);
PgParam PgDouble(double value);  // every bit kept (17 significant digits)
PgParam PgBytes(std::string_view bytes);
PgParam PgNull();

// A statement's result, cleared when it goes.
class PgResult {
 public:
  explicit PgResult(PGresult* result) : result_(result, &PQclear) {}
  int rows() const { return PQntuples(result_.get()); }
  // The value of a column as bytes (text, or a binary result's raw bytes).
  std::string_view Value(int row, int column) const;
  // Rows an INSERT, UPDATE or DELETE changed.
  int affected_rows() const { return std::atoi(PQcmdTuples(result_.get())); }
  bool IsNull(int row, int column) const { return PQgetisnull(result_.get(), row, column) != 0; }
  // A text result's integer column; INTERNAL naming `what` when malformed.
  absl::StatusOr<int64_t> Int(int row, int column) const;
  absl::StatusOr<uint64_t> Uint(int row, int column) const;

 private:
  std::unique_ptr<PGresult, decltype(&PQclear)> result_;
};

// How long a statement may wait for the database's answer (Exec). The
// longest a store sends (listing 50,000 frames' metadata) answers in about
// a second.
inline constexpr absl::Duration kPgAnswerTimeout = absl::Seconds(15);

// One connection to the database. Not thread-safe: one user at a time (a
// PgPool lease).
class PgConnection {
 public:
  // UNAVAILABLE naming `name` (the store, password-free) when the database
  // cannot be reached.
  static absl::StatusOr<std::unique_ptr<PgConnection>> Connect(const std::string& conninfo,
                                                               const std::string& name);
  ~PgConnection();
  PgConnection(const PgConnection&) = delete;
  PgConnection& operator=(const PgConnection&) = delete;

  // Runs one statement; results as text, or all columns in binary with
  // `binary_result` (bytea: the raw bytes). The error names `what`. With no
  // answer within `timeout` (a database host gone without closing its
  // connections, or a network that stopped passing packets: TCP then has
  // nothing to report for minutes), UNAVAILABLE, and the connection is
  // lost (the pool drops it).
  absl::StatusOr<PgResult> Exec(std::string_view sql, const std::vector<PgParam>& params,
                                std::string_view what, bool binary_result = false,
                                absl::Duration timeout = kPgAnswerTimeout);
  // Runs a script of statements without parameters (a migration).
  absl::Status ExecScript(std::string_view sql, std::string_view what);

  // False once the connection is lost (the pool drops it).
  bool healthy() const { return !timed_out_ && PQstatus(conn_) == CONNECTION_OK; }
  // For an idle connection: false when the server has closed it meanwhile
  // (a restart's "terminating connection" and EOF wait on its socket),
  // which healthy() only learns at the next statement. Never blocks.
  bool StillOpen();
  PGconn* raw() { return conn_; }
  // The server process of the connection, as it was when made (libpq
  // answers 0 once the connection is lost).
  int backend_pid() const { return backend_pid_; }
  const std::string& name() const { return name_; }

 private:
  PgConnection(PGconn* conn, std::string name)
      : conn_(conn), name_(std::move(name)), backend_pid_(PQbackendPID(conn)) {}
  absl::Status ErrorOf(const PGresult* result, std::string_view what) const;
  // Sends what PQsendQueryParams queued and waits for the whole answer, up
  // to `timeout` (then timed_out_).
  absl::Status AwaitAnswer(std::string_view what, absl::Duration timeout);

  PGconn* const conn_;
  const std::string name_;
  const int backend_pid_;
  bool timed_out_ = false;
};

// Runs `body` in a transaction on `conn`: BEGIN, body, COMMIT; ROLLBACK when
// the body fails (its status returned). OK means committed.
template <typename Body>
absl::Status InTransaction(PgConnection& conn, Body&& body);

// Up to `size` connections shared by threads: Acquire waits while all are
// leased, reuses an idle one or connects anew; a lease returns its
// connection when it goes, unless the connection was lost.
class PgPool {
 public:
  PgPool(std::string conninfo, std::string name, int size)
      : conninfo_(std::move(conninfo)), name_(std::move(name)), size_(size) {}

  class Lease {
   public:
    Lease(PgPool* pool, std::unique_ptr<PgConnection> conn) : pool_(pool), conn_(std::move(conn)) {}
    Lease(Lease&& other) noexcept = default;
    ~Lease();
    PgConnection& operator*() { return *conn_; }
    PgConnection* operator->() { return conn_.get(); }

   private:
    PgPool* pool_;
    std::unique_ptr<PgConnection> conn_;
  };

  absl::StatusOr<Lease> Acquire();
  // True when `pid` is the server process (backend) of one of this pool's
  // connections: its notifications are this store's own.
  bool IsOwnBackend(int pid);
  const std::string& name() const { return name_; }
  const std::string& conninfo() const { return conninfo_; }

 private:
  void Return(std::unique_ptr<PgConnection> conn);

  const std::string conninfo_;
  const std::string name_;
  const int size_;
  std::mutex mu_;
  std::condition_variable returned_;
  std::vector<std::unique_ptr<PgConnection>> idle_;  // guarded by mu_
  int leased_ = 0;                                   // guarded by mu_
  std::set<int> backends_;                           // guarded by mu_
};

// "postgres://user@host:port/dbname" of a connection string or URI, without
// its password or other options: what messages name.
std::string PgDisplayName(const std::string& conninfo);

template <typename Body>
absl::Status InTransaction(PgConnection& conn, Body&& body) {
  absl::StatusOr<PgResult> begun = conn.Exec("BEGIN", {}, "BEGIN");
  if (!begun.ok()) return begun.status();
  absl::Status status = body();
  if (!status.ok()) {
    (void)conn.Exec("ROLLBACK", {}, "ROLLBACK");
    return status;
  }
  absl::StatusOr<PgResult> committed = conn.Exec("COMMIT", {}, "COMMIT");
  return committed.status();
}

}  // namespace locus::storage::internal

#endif  // LOCUS_STORAGE_INTERNAL_PG_CONNECTION_H_
