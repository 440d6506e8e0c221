// What retention costs a Put on the PostgreSQL store as the table grows:
// the database filled with N frames (one real frame's row copied N times
// by SQL), then Puts of new frames with --retain_frames N (each reclaims the
// oldest: the steady state of a full store) and with no retention. Prints
// ms per Put. Starts its own cluster (tests/support/postgres_cluster.sh).
//
//   build/tests/bench/locus_postgres_retention_bench [N ...]   (default 1000 10000 50000)

#include <libpq-fe.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "storage/frame_store.h"
#include "tests/storage/stored_frames.h"
#include "tests/support/test_postgres.h"

namespace {

using locus::storage::FrameStore;
using locus::storage::RetentionPolicy;

constexpr int kPuts = 100;

bool Sql(const std::string& uri, const std::string& sql) {
  PGconn* conn = PQconnectdb(uri.c_str());
  PGresult* result = PQexec(conn, sql.c_str());
  const bool ok = PQresultStatus(result) == PGRES_COMMAND_OK;
  if (!ok) std::fprintf(stderr, "%s: %s\n", sql.c_str(), PQerrorMessage(conn));
  PQclear(result);
  PQfinish(conn);
  return ok;
}

// A database holding `frames` rows, frame ids 0..frames-1, acquired 1 ns apart.
std::unique_ptr<locus::testing::TestPostgres::Database> Filled(
    const locus::testing::TestPostgres& cluster, uint64_t frames) {
  auto database = cluster.NewDatabase();
  if (!database.ok()) return nullptr;
  {
    auto store = locus::storage::OpenFrameStore("postgres:" + (*database)->uri());
    if (!store.ok() || !(*store)->Put(locus::testing::MakeStoredFrame("b", 0, 1'000'000)).ok()) {
      return nullptr;
    }
  }
  const std::string fill = absl::StrCat(
      "INSERT INTO locus_frames SELECT source_id, g, acquired_ns + g, received_ns + g,"
      " sensor_in_world, footprint, record_bytes, info, record FROM locus_frames,"
      " generate_series(1, ",
      frames - 1, ") g WHERE frame_id = 0");
  if (!Sql((*database)->uri(), fill) || !Sql((*database)->uri(), "VACUUM ANALYZE locus_frames")) {
    return nullptr;
  }
  return *std::move(database);
}

// ms per Put of kPuts new frames, newer than every stored one.
double MsPerPut(const std::string& uri, const RetentionPolicy& retention, uint64_t first_id) {
  auto store = locus::storage::OpenFrameStore("postgres:" + uri, {retention, {}});
  if (!store.ok()) return -1;
  std::vector<locus::core::PreprocessedFrame> frames;
  for (uint64_t id = first_id; id < first_id + kPuts; ++id) {
    frames.push_back(locus::testing::MakeStoredFrame("b", id, 2'000'000'000 + int64_t(id)));
  }
  const auto start = std::chrono::steady_clock::now();
  for (const auto& frame : frames) {
    if (!(*store)->Put(frame).ok()) return -1;
  }
  const std::chrono::duration<double, std::milli> took = std::chrono::steady_clock::now() - start;
  return took.count() / kPuts;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<uint64_t> sizes = {1000, 10000, 50000};
  if (argc > 1) {
    sizes.clear();
    for (int i = 1; i < argc; ++i) sizes.push_back(std::strtoull(argv[i], nullptr, 10));
  }
  auto cluster = locus::testing::TestPostgres::Shared();
  if (!cluster.ok()) return 1;
  for (const uint64_t n : sizes) {
    auto database = Filled(**cluster, n);
    if (database == nullptr) return 1;
    const double none = MsPerPut(database->uri(), {}, n);
    const double by_count = MsPerPut(database->uri(), {.max_frames = n}, n + kPuts);
    std::printf(
        "%llu frames: %.2f ms/put without retention, %.2f ms/put with --retain_frames %llu\n",
        static_cast<unsigned long long>(n), none, by_count, static_cast<unsigned long long>(n));
  }
  return 0;
}
