#ifndef LOCUS_TESTS_SUPPORT_TEST_POSTGRES_H_
#define LOCUS_TESTS_SUPPORT_TEST_POSTGRES_H_

// A real PostgreSQL 15 + PostGIS cluster for tests, and a fresh database in
// it per test. Under CTest the cluster is the one the `postgres` fixture
// started (tests/CMakeLists.txt: its directory in $LOCUS_TEST_POSTGRES_DIR);
// a test binary run by hand starts its own with
// tests/support/postgres_cluster.sh and stops it at exit.

#include <libpq-fe.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"

namespace locus::testing {

class TestPostgres {
 public:
  // The process's cluster, started on first use. FAILED_PRECONDITION when
  // it cannot be started (the script's output is on stderr).
  static absl::StatusOr<TestPostgres*> Shared() {
    static TestPostgres* const shared = Start();
    if (shared == nullptr) {
      return absl::FailedPreconditionError(
          "no PostgreSQL cluster for the tests: see tests/support/postgres_cluster.sh's output");
    }
    return shared;
  }

  // A cluster of the caller's own in a fresh directory, stopped and removed
  // when it goes: for a test that stops the database server (Halt), which
  // would break the other tests sharing the fixture's cluster.
  static absl::StatusOr<std::unique_ptr<TestPostgres>> StartOwn() {
    std::string dir = absl::StrCat("/tmp/locus-pg-", ::getpid(), "-XXXXXX");
    if (::mkdtemp(dir.data()) == nullptr) {
      return absl::InternalError(absl::StrCat("mkdtemp ", dir, " failed"));
    }
    std::unique_ptr<TestPostgres> cluster(new TestPostgres(dir, /*owned=*/true));
    if (absl::Status started = cluster->RunScript("start"); !started.ok()) return started;
    return cluster;
  }

  // Stops the database server (pg_ctl -m fast: every session is cut, as in
  // an outage) and starts it again on the same socket with the same data.
  absl::Status Halt() const { return RunScript("halt"); }
  absl::Status Resume() const { return RunScript("resume"); }

  // A database holding PostGIS, dropped when the returned object goes.
  class Database {
   public:
    Database(const TestPostgres* cluster, std::string name)
        : cluster_(cluster), name_(std::move(name)) {}
    ~Database() { (void)cluster_->Admin(absl::StrCat("DROP DATABASE ", name_, " WITH (FORCE)")); }
    Database(const Database&) = delete;
    Database& operator=(const Database&) = delete;
    // libpq URI of the database.
    std::string uri() const { return cluster_->UriOf(name_); }
    const std::string& name() const { return name_; }

   private:
    const TestPostgres* cluster_;
    std::string name_;
  };

  // A fresh database on the shared cluster (Shared, then NewDatabase).
  static absl::StatusOr<std::unique_ptr<Database>> NewSharedDatabase() {
    absl::StatusOr<TestPostgres*> cluster = Shared();
    if (!cluster.ok()) return cluster.status();
    return (*cluster)->NewDatabase();
  }

  absl::StatusOr<std::unique_ptr<Database>> NewDatabase() const {
    static std::atomic<int> next{0};
    const std::string name = absl::StrCat("locus_test_", ::getpid(), "_", next++);
    const absl::Status created = Admin(
        absl::StrCat("CREATE DATABASE ", name, " TEMPLATE locus_template STRATEGY FILE_COPY"));
    if (!created.ok()) return created;
    return std::make_unique<Database>(this, name);
  }

  // Runs one statement in the cluster's "postgres" database.
  absl::Status Admin(const std::string& sql) const {
    PGconn* conn = PQconnectdb(UriOf("postgres").c_str());
    absl::Status status;
    if (PQstatus(conn) != CONNECTION_OK) {
      status = absl::UnavailableError(PQerrorMessage(conn));
    } else {
      PGresult* result = PQexec(conn, sql.c_str());
      if (PQresultStatus(result) != PGRES_COMMAND_OK && PQresultStatus(result) != PGRES_TUPLES_OK) {
        status = absl::InternalError(absl::StrCat(sql, ": ", PQresultErrorMessage(result)));
      }
      PQclear(result);
    }
    PQfinish(conn);
    return status;
  }

  std::string UriOf(const std::string& database) const {
    return absl::StrCat("postgresql://locus@/", database, "?host=", dir_);
  }
  const std::string& dir() const { return dir_; }

  ~TestPostgres() {
    if (owned_) {
      (void)std::system(absl::StrCat(LOCUS_POSTGRES_CLUSTER_SCRIPT, " stop ", dir_).c_str());
    }
  }

 private:
  TestPostgres(std::string dir, bool owned) : dir_(std::move(dir)), owned_(owned) {}

  absl::Status RunScript(const std::string& action) const {
    const std::string command =
        absl::StrCat(LOCUS_POSTGRES_CLUSTER_SCRIPT, " ", action, " ", dir_, " > /dev/null");
    if (std::system(command.c_str()) != 0) {
      return absl::InternalError(absl::StrCat(command, " failed"));
    }
    return absl::OkStatus();
  }

  static TestPostgres* Start() {
    static std::unique_ptr<TestPostgres> holder;  // stops an owned cluster at exit
    if (const char* fixture = std::getenv("LOCUS_TEST_POSTGRES_DIR");
        fixture != nullptr && std::filesystem::exists(std::string(fixture) + "/uri")) {
      holder.reset(new TestPostgres(fixture, /*owned=*/false));
      return holder.get();
    }
    // A short path: the server's socket lives in it (sockaddr_un).
    std::string dir = absl::StrCat("/tmp/locus-pg-", ::getpid(), "-XXXXXX");
    if (::mkdtemp(dir.data()) == nullptr) return nullptr;
    const std::string start = absl::StrCat(LOCUS_POSTGRES_CLUSTER_SCRIPT, " start ", dir);
    holder.reset(new TestPostgres(dir, /*owned=*/true));
    if (std::system(start.c_str()) != 0) return nullptr;
    return holder.get();
  }

  const std::string dir_;
  const bool owned_;
};

}  // namespace locus::testing

#endif  // LOCUS_TESTS_SUPPORT_TEST_POSTGRES_H_
