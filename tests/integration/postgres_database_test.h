#ifndef LOCUS_TESTS_INTEGRATION_POSTGRES_DATABASE_TEST_H_
#define LOCUS_TESTS_INTEGRATION_POSTGRES_DATABASE_TEST_H_

// What every PostgreSQL integration test sets up before its programs run: a
// fresh temporary directory, the log the programs write in it (printed, and
// the directory kept for a look, when the test failed), and a fresh
// database. The database is on the cluster the tests share (the CTest
// `postgres` fixture), or, for a suite deriving from PostgresOwnClusterTest,
// on a cluster of the suite's own that its tests may stop.

#include <cstdio>
#include <memory>
#include <string>
#include <utility>

#include "gtest/gtest.h"
#include "tests/integration/child_process.h"
#include "tests/support/status_matchers.h"
#include "tests/support/test_postgres.h"

namespace locus::testing {

class PostgresDatabaseTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeTempDir();
    log_ = dir_ + "/programs.log";
    absl::StatusOr<std::unique_ptr<TestPostgres::Database>> database = NewDatabase();
    ASSERT_THAT(database, IsOk());
    database_ = *std::move(database);
  }
  // A suite that stops processes of its own stops them first, then calls
  // this.
  void TearDown() override { KeepForALookIfFailed(dir_, log_, HasFailure()); }

  // The database of the test: on the shared cluster unless overridden.
  virtual absl::StatusOr<std::unique_ptr<TestPostgres::Database>> NewDatabase() {
    return TestPostgres::NewSharedDatabase();
  }

  std::string dir_;
  std::string log_;
  std::unique_ptr<TestPostgres::Database> database_;
};

// For a suite that stops its database server (TestPostgres::Halt), which
// would break the tests sharing the fixture's cluster: a cluster of the
// suite's own (TestPostgres::StartOwn), started before its first test and
// removed after its last, running again after each test.
class PostgresOwnClusterTest : public PostgresDatabaseTest {
 protected:
  static void SetUpTestSuite() {
    absl::StatusOr<std::unique_ptr<TestPostgres>> cluster = TestPostgres::StartOwn();
    if (cluster.ok()) {
      cluster_ = cluster->release();
    } else {
      std::fprintf(stderr, "%s\n", cluster.status().ToString().c_str());
    }
  }
  static void TearDownTestSuite() {
    delete cluster_;
    cluster_ = nullptr;
  }
  void TearDown() override {
    ResumeCluster();
    PostgresDatabaseTest::TearDown();
  }
  // Starts the cluster again after a test stopped it (harmless when it
  // runs): before stopping servers that would wait on it.
  static void ResumeCluster() {
    if (cluster_ != nullptr) (void)cluster_->Resume();
  }
  absl::StatusOr<std::unique_ptr<TestPostgres::Database>> NewDatabase() override {
    if (cluster_ == nullptr) {
      return absl::FailedPreconditionError("no PostgreSQL cluster of the suite's own");
    }
    return cluster_->NewDatabase();
  }

  static const TestPostgres& cluster() { return *cluster_; }

 private:
  static inline TestPostgres* cluster_ = nullptr;
};

}  // namespace locus::testing

#endif  // LOCUS_TESTS_INTEGRATION_POSTGRES_DATABASE_TEST_H_
