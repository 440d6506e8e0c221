#include "storage/internal/pg_connection.h"

#include <poll.h>

#include <cerrno>
#include <utility>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace locus::storage::internal {
namespace {

// The canonical code of a PostgreSQL error (SQLSTATE, Appendix A of its
// manual): the server unreachable, shutting down or not yet accepting
// connections is UNAVAILABLE (try again); out of disk, memory or
// connections RESOURCE_EXHAUSTED; a serialization failure or deadlock
// ABORTED; anything else INTERNAL (a bug or a schema not ours).
absl::StatusCode CodeOf(std::string_view sqlstate) {
  if (sqlstate.starts_with("08") || sqlstate == "57P01" || sqlstate == "57P02" ||
      sqlstate == "57P03") {
    return absl::StatusCode::kUnavailable;
  }
  if (sqlstate.starts_with("53")) return absl::StatusCode::kResourceExhausted;
  if (sqlstate.starts_with("40")) return absl::StatusCode::kAborted;
  return absl::StatusCode::kInternal;
}

std::string Trimmed(const char* message) {
  std::string text = message == nullptr ? "" : message;
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  return text;
}

}  // namespace

PgParam PgText(std::string value) { return {std::move(value), false, false}; }
PgParam PgInt(int64_t value) { return PgText(absl::StrCat(value)); }
PgParam PgUint(uint64_t value) { return PgText(absl::StrCat(value)); }
PgParam PgDouble(double value) { return PgText(absl::StrFormat("%.17g", value)); }
PgParam PgBytes(std::string_view bytes) { return {std::string(bytes), true, false}; }
PgParam PgNull() { return {"", false, true}; }

std::string_view PgResult::Value(int row, int column) const {
  return std::string_view(PQgetvalue(result_.get(), row, column),
                          PQgetlength(result_.get(), row, column));
}

absl::StatusOr<int64_t> PgResult::Int(int row, int column) const {
  int64_t value = 0;
  if (!absl::SimpleAtoi(AsAbsl(Value(row, column)), &value)) {
    return absl::InternalError(absl::StrCat("column ", PQfname(result_.get(), column),
                                            ": not an integer: \"", AsAbsl(Value(row, column)),
                                            "\""));
  }
  return value;
}

absl::StatusOr<uint64_t> PgResult::Uint(int row, int column) const {
  uint64_t value = 0;
  if (!absl::SimpleAtoi(AsAbsl(Value(row, column)), &value)) {
    return absl::InternalError(absl::StrCat("column ", PQfname(result_.get(), column),
                                            ": not an unsigned integer: \"",
                                            AsAbsl(Value(row, column)), "\""));
  }
  return value;
}

absl::StatusOr<std::unique_ptr<PgConnection>> PgConnection::Connect(const std::string& conninfo,
                                                                    const std::string& name) {
  PGconn* conn = PQconnectdb(conninfo.c_str());
  if (conn == nullptr) return absl::ResourceExhaustedError(name + ": no memory for a connection");
  if (PQstatus(conn) != CONNECTION_OK) {
    const std::string message = Trimmed(PQerrorMessage(conn));
    PQfinish(conn);
    return absl::UnavailableError(
        absl::StrCat(name, ": cannot connect to the database: ", message));
  }
  // Notices ("already exists, skipping") are not errors: kept off stderr.
  PQsetNoticeProcessor(
      conn, [](void*, const char*) {}, nullptr);
  // Exec waits with a deadline (AwaitAnswer), so nothing may block in
  // libpq's sends. PQexec (ExecScript) blocks as before, by libpq's rule.
  PQsetnonblocking(conn, 1);
  return std::unique_ptr<PgConnection>(new PgConnection(conn, name));
}

PgConnection::~PgConnection() { PQfinish(conn_); }

absl::Status PgConnection::ErrorOf(const PGresult* result, std::string_view what) const {
  if (result == nullptr || PQstatus(conn_) != CONNECTION_OK) {
    return absl::UnavailableError(absl::StrCat(name_, ": ", AsAbsl(what),
                                               ": the database connection ",
                                               "failed: ", Trimmed(PQerrorMessage(conn_))));
  }
  const char* sqlstate = PQresultErrorField(result, PG_DIAG_SQLSTATE);
  return absl::Status(
      CodeOf(sqlstate == nullptr ? "" : sqlstate),
      absl::StrCat(name_, ": ", AsAbsl(what), ": ", Trimmed(PQresultErrorMessage(result)),
                   " (SQLSTATE ", sqlstate == nullptr ? "none" : sqlstate, ")"));
}

absl::StatusOr<PgResult> PgConnection::Exec(std::string_view sql,
                                            const std::vector<PgParam>& params,
                                            std::string_view what, bool binary_result,
                                            absl::Duration timeout) {
  std::vector<const char*> values;
  std::vector<int> lengths;
  std::vector<int> formats;
  for (const PgParam& param : params) {
    values.push_back(param.null ? nullptr : param.value.data());
    lengths.push_back(static_cast<int>(param.value.size()));
    formats.push_back(param.binary ? 1 : 0);
  }
  const std::string statement(sql);
  if (PQsendQueryParams(conn_, statement.c_str(), static_cast<int>(params.size()),
                        /*paramTypes=*/nullptr, values.data(), lengths.data(), formats.data(),
                        binary_result ? 1 : 0) == 0) {
    return ErrorOf(nullptr, what);
  }
  if (absl::Status answered = AwaitAnswer(what, timeout); !answered.ok()) return answered;
  // One statement: one result (the last kept, as PQexecParams would).
  PGresult* raw = nullptr;
  while (PGresult* next = PQgetResult(conn_)) {
    if (raw != nullptr) PQclear(raw);
    raw = next;
  }
  const ExecStatusType status = raw == nullptr ? PGRES_FATAL_ERROR : PQresultStatus(raw);
  PgResult result(raw);
  if (status != PGRES_COMMAND_OK && status != PGRES_TUPLES_OK) return ErrorOf(raw, what);
  return result;
}

absl::Status PgConnection::AwaitAnswer(std::string_view what, absl::Duration timeout) {
  const absl::Time deadline = absl::Now() + timeout;
  // Until the statement is sent (PQflush 0) and its answer read (not busy).
  for (;;) {
    const int flushed = PQflush(conn_);
    if (flushed < 0) return ErrorOf(nullptr, what);
    if (flushed == 0 && PQisBusy(conn_) == 0) return absl::OkStatus();
    pollfd fd{PQsocket(conn_), static_cast<short>(POLLIN | (flushed == 1 ? POLLOUT : 0)), 0};
    if (fd.fd < 0) return ErrorOf(nullptr, what);
    const int64_t left_ms = absl::ToInt64Milliseconds(deadline - absl::Now());
    const int ready = left_ms > 0 ? ::poll(&fd, 1, static_cast<int>(left_ms)) : 0;
    if (ready == 0) {
      timed_out_ = true;
      return absl::UnavailableError(absl::StrCat(name_, ": ", AsAbsl(what),
                                                 ": no answer from the database within ",
                                                 absl::FormatDuration(timeout)));
    }
    if (ready < 0 && errno != EINTR) return ErrorOf(nullptr, what);
    if ((fd.revents & (POLLIN | POLLERR | POLLHUP)) != 0 && PQconsumeInput(conn_) == 0) {
      return ErrorOf(nullptr, what);
    }
  }
}

absl::Status PgConnection::ExecScript(std::string_view sql, std::string_view what) {
  const std::string script(sql);
  // PQexec stops at a failing statement and answers its error.
  PGresult* raw = PQexec(conn_, script.c_str());
  const ExecStatusType status = raw == nullptr ? PGRES_FATAL_ERROR : PQresultStatus(raw);
  PgResult result(raw);
  if (status != PGRES_COMMAND_OK && status != PGRES_TUPLES_OK) return ErrorOf(raw, what);
  return absl::OkStatus();
}

bool PgConnection::StillOpen() {
  pollfd fd{PQsocket(conn_), POLLIN, 0};
  if (fd.fd < 0) return false;
  // Readable while idle: the server spoke unasked, which a pool's
  // connection (it LISTENs to nothing) hears only as the FATAL error it
  // sends before it closes, or closed. libpq would read that error only
  // at the next statement, and fail it; at worst this costs a reconnect.
  if (::poll(&fd, 1, 0) != 0) return false;
  return healthy();
}

PgPool::Lease::~Lease() {
  if (pool_ != nullptr && conn_ != nullptr) pool_->Return(std::move(conn_));
}

absl::StatusOr<PgPool::Lease> PgPool::Acquire() {
  std::unique_ptr<PgConnection> conn;
  {
    std::unique_lock<std::mutex> lock(mu_);
    returned_.wait(lock, [&] { return leased_ < size_; });
    ++leased_;
    // An idle connection the server closed (a database restart) is
    // dropped here rather than failing the caller's first statement.
    while (conn == nullptr && !idle_.empty()) {
      conn = std::move(idle_.back());
      idle_.pop_back();
      if (!conn->StillOpen()) {
        backends_.erase(conn->backend_pid());
        conn.reset();
      }
    }
  }
  if (conn == nullptr) {
    absl::StatusOr<std::unique_ptr<PgConnection>> connected =
        PgConnection::Connect(conninfo_, name_);
    if (!connected.ok()) {
      Return(nullptr);
      return connected.status();
    }
    conn = *std::move(connected);
    std::lock_guard<std::mutex> lock(mu_);
    backends_.insert(conn->backend_pid());
  }
  return Lease(this, std::move(conn));
}

bool PgPool::IsOwnBackend(int pid) {
  std::lock_guard<std::mutex> lock(mu_);
  return backends_.contains(pid);
}

void PgPool::Return(std::unique_ptr<PgConnection> conn) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    --leased_;
    // A lost connection is dropped: the next Acquire connects anew.
    if (conn != nullptr && conn->healthy()) {
      idle_.push_back(std::move(conn));
    } else if (conn != nullptr) {
      backends_.erase(conn->backend_pid());
    }
  }
  returned_.notify_one();
}

std::string PgDisplayName(const std::string& conninfo) {
  char* error = nullptr;
  PQconninfoOption* options = PQconninfoParse(conninfo.c_str(), &error);
  if (options == nullptr) {
    PQfreemem(error);
    return "postgres:(unparsable connection string)";
  }
  std::string user, host, port, dbname;
  for (PQconninfoOption* option = options; option->keyword != nullptr; ++option) {
    const std::string_view keyword = option->keyword;
    const std::string value = option->val == nullptr ? "" : option->val;
    if (keyword == "user") user = value;
    if (keyword == "host") host = value;
    if (keyword == "port") port = value;
    if (keyword == "dbname") dbname = value;
  }
  PQconninfoFree(options);
  return absl::StrCat("postgres://", user, user.empty() ? "" : "@", host, port.empty() ? "" : ":",
                      port, "/", dbname);
}

}  // namespace locus::storage::internal
