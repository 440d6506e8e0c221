#include "storage/postgres_frame_store.h"

#include <algorithm>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "core/status_macros.h"
#include "storage/internal/frame_index.h"
#include "storage/internal/pg_change_feed.h"
#include "storage/internal/pg_connection.h"
#include "storage/internal/pg_migrations.h"
#include "storage/internal/record_format.h"
#include "storage/internal/same_frame.h"

namespace locus::storage {
namespace {

using internal::KeyForMessage;
using internal::PgBytes;
using internal::PgDouble;
using internal::PgInt;
using internal::PgParam;
using internal::PgResult;
using internal::PgText;
using internal::PgUint;

// Connections per store: Puts and Gets of the ingest and map threads run
// side by side up to this many.
constexpr int kPoolSize = 8;

// How long CheckWritable trusts the database's last answer: the health
// service polls it every 100 ms; one query a second per replica finds an
// outage within about a second.
constexpr absl::Duration kContactInterval = absl::Seconds(1);
// How long CheckWritable waits for the database to answer.
constexpr absl::Duration kPingTimeout = absl::Seconds(2);

constexpr char kInsertFrame[] =
    "INSERT INTO locus_frames (source_id, frame_id, acquired_ns, received_ns, sensor_in_world,"
    " footprint, record_bytes, info, record) VALUES ($1, $2, $3, $4, $5::float8[],"
    " ST_MakeEnvelope($6, $7, $8, $9), $10, $11, $12)"
    " ON CONFLICT (source_id, frame_id) DO NOTHING";

// Frames received longer than the age limit before the newest one.
constexpr char kReclaimByAge[] =
    "DELETE FROM locus_frames WHERE received_ns <"
    " (SELECT max(received_ns) FROM locus_frames) - $1::bigint"
    " RETURNING source_id, frame_id::text, acquired_ns";

// Of the $3 oldest frames (List's order reversed, read off the acquisition
// index), those whose newer frames fill the count ($1) or byte ($2) limit:
// OutsideSizeRetention, frame by frame. What lies outside is a prefix of the
// oldest (the frames and bytes newer than a frame only shrink towards the
// newest), and the newer counts are the totals (locus_frame_totals, kept by
// triggers) less the frames up to it, so no statement reads the whole table.
constexpr char kReclaimBySize[] =
    "WITH oldest AS (SELECT source_id, frame_id, row_number() OVER older AS through_frames,"
    " sum(record_bytes) OVER older AS through_bytes FROM (SELECT source_id, frame_id,"
    " acquired_ns, record_bytes FROM locus_frames"
    " ORDER BY acquired_ns, frame_id, source_id DESC LIMIT $3::bigint) o"
    " WINDOW older AS (ORDER BY acquired_ns, frame_id, source_id DESC ROWS UNBOUNDED PRECEDING))"
    " DELETE FROM locus_frames f USING oldest r, locus_frame_totals t"
    " WHERE f.source_id = r.source_id AND f.frame_id = r.frame_id"
    " AND (($1::bigint > 0 AND t.frames - r.through_frames >= $1::bigint)"
    " OR ($2::bigint > 0 AND t.frames - r.through_frames > 0"
    " AND t.record_bytes - r.through_bytes >= $2::bigint))"
    " RETURNING f.source_id, f.frame_id::text, f.acquired_ns";

// The oldest frames kReclaimBySize looks at first; while it reclaims every
// one it looks at, it looks again at twice as many.
constexpr uint64_t kFirstReclaimWindow = 64;

std::vector<PgParam> KeyParams(const FrameKey& key) {
  return {PgText(key.source_id), PgUint(key.frame_id)};
}

// The row of a frame the store took: its record, index entry and columns.
std::vector<PgParam> RowParams(const FrameInfo& info, const std::string& record) {
  std::vector<std::string> pose;
  const Eigen::Matrix4d matrix = info.sensor_in_world.matrix();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) pose.push_back(PgDouble(matrix(r, c)).value);
  }
  std::vector<PgParam> params = KeyParams(info.key);
  params.push_back(PgInt(info.acquired_ns));
  params.push_back(PgInt(info.received_ns));
  params.push_back(PgText(absl::StrCat("{", absl::StrJoin(pose, ","), "}")));
  const bool has_points = info.points_min_world_m.x() <= info.points_max_world_m.x() &&
                          info.points_min_world_m.y() <= info.points_max_world_m.y();
  for (const double bound : {info.points_min_world_m.x(), info.points_min_world_m.y(),
                             info.points_max_world_m.x(), info.points_max_world_m.y()}) {
    params.push_back(has_points ? PgDouble(bound) : internal::PgNull());
  }
  params.push_back(PgUint(record.size()));
  params.push_back(PgBytes(internal::EncodeIndexValue(info, record.size())));
  params.push_back(PgBytes(record));
  return params;
}

// The index entries of rows of `info`, List's order.
absl::StatusOr<std::vector<FrameInfo>> DecodeInfos(const PgResult& rows) {
  std::vector<FrameInfo> infos;
  infos.reserve(rows.rows());
  for (int row = 0; row < rows.rows(); ++row) {
    LOCUS_ASSIGN_OR_RETURN(FrameInfo info, internal::DecodeIndexValue(rows.Value(row, 0)));
    infos.push_back(std::move(info));
  }
  std::sort(infos.begin(), infos.end(), internal::NewerThan);
  return infos;
}

// A polygon as well-known text, its ring closed, every double exact.
std::string PolygonWkt(const core::Polygon2& polygon) {
  std::vector<std::string> points;
  for (const Eigen::Vector2d& v : polygon.vertices_m) {
    points.push_back(absl::StrCat(PgDouble(v.x()).value, " ", PgDouble(v.y()).value));
  }
  if (!points.empty()) points.push_back(points.front());
  return absl::StrCat("POLYGON((", absl::StrJoin(points, ","), "))");
}

// Keys (and acquisition times) of the rows a DELETE ... RETURNING reclaimed,
// oldest first.
absl::Status AppendReclaimed(const PgResult& rows, std::vector<FrameKey>* evicted) {
  std::vector<std::pair<int64_t, FrameKey>> reclaimed;
  for (int row = 0; row < rows.rows(); ++row) {
    LOCUS_ASSIGN_OR_RETURN(const uint64_t frame_id, rows.Uint(row, 1));
    LOCUS_ASSIGN_OR_RETURN(const int64_t acquired_ns, rows.Int(row, 2));
    reclaimed.push_back({acquired_ns, {std::string(rows.Value(row, 0)), frame_id}});
  }
  std::sort(reclaimed.begin(), reclaimed.end(), [](const auto& a, const auto& b) {
    if (a.first != b.first) return a.first < b.first;
    return a.second.frame_id < b.second.frame_id;
  });
  for (auto& [acquired_ns, key] : reclaimed) evicted->push_back(std::move(key));
  return absl::OkStatus();
}

class PostgresFrameStore final : public FrameStore {
 public:
  PostgresFrameStore(const std::string& conninfo, const RetentionPolicy& retention,
                     ReceiveClock clock)
      : retention_(retention),
        clock_(std::move(clock)),
        pool_(conninfo, internal::PgDisplayName(conninfo), kPoolSize) {}

  absl::Status Open() {
    LOCUS_ASSIGN_OR_RETURN(internal::PgPool::Lease conn, pool_.Acquire());
    LOCUS_RETURN_IF_ERROR(internal::ApplyPgMigrations(*conn));
    // A tighter policy than the last run's reclaims at once.
    std::vector<FrameKey> evicted;
    if (retention_.unlimited()) return absl::OkStatus();
    return internal::InTransaction(*conn, [&]() -> absl::Status {
      LOCUS_RETURN_IF_ERROR(LockWrites(*conn));
      return ReclaimLocked(*conn, &evicted);
    });
  }

  absl::StatusOr<PutResult> Put(const core::PreprocessedFrame& frame) override {
    LOCUS_RETURN_IF_ERROR(internal::ValidateForStorage(frame));
    const int64_t received_ns = ReceivedNow(clock_);
    const std::string record = internal::EncodeFrameRecord(frame, received_ns);
    FrameInfo info = InfoOf(frame);
    info.received_ns = received_ns;
    absl::StatusOr<PutResult> put = PutRecord(info, record);
    if (put.ok() && !put->newly_stored) {
      // The key was taken: the same frame again, or another one.
      LOCUS_ASSIGN_OR_RETURN(const core::PreprocessedFrame stored, Get(info.key));
      LOCUS_RETURN_IF_ERROR(internal::CheckSameFrame(stored.frame, frame.frame));
    }
    NoteWrite(put.status());
    return put;
  }

  absl::StatusOr<core::PreprocessedFrame> Get(const FrameKey& key) const override {
    LOCUS_ASSIGN_OR_RETURN(internal::PgPool::Lease conn, pool_.Acquire());
    LOCUS_ASSIGN_OR_RETURN(
        PgResult rows,
        conn->Exec("SELECT record FROM locus_frames WHERE source_id = $1 AND frame_id = $2",
                   KeyParams(key), absl::StrCat("reading frame ", KeyForMessage(key)),
                   /*binary_result=*/true));
    if (rows.rows() == 0) {
      return absl::NotFoundError(absl::StrCat("frame ", KeyForMessage(key), " is not stored"));
    }
    return internal::DecodeFrameRecord(rows.Value(0, 0), key);
  }

  // The record and the index entry of one row, read together.
  absl::StatusOr<StoredFrame> GetStored(const FrameKey& key) const override {
    LOCUS_ASSIGN_OR_RETURN(internal::PgPool::Lease conn, pool_.Acquire());
    LOCUS_ASSIGN_OR_RETURN(
        PgResult rows,
        conn->Exec("SELECT record, info FROM locus_frames WHERE source_id = $1 AND frame_id = $2",
                   KeyParams(key), absl::StrCat("reading frame ", KeyForMessage(key)),
                   /*binary_result=*/true));
    if (rows.rows() == 0) {
      return absl::NotFoundError(absl::StrCat("frame ", KeyForMessage(key), " is not stored"));
    }
    LOCUS_ASSIGN_OR_RETURN(core::PreprocessedFrame frame,
                           internal::DecodeFrameRecord(rows.Value(0, 0), key));
    LOCUS_ASSIGN_OR_RETURN(FrameInfo info, internal::DecodeIndexValue(rows.Value(0, 1)));
    return StoredFrame{std::move(frame), std::move(info)};
  }

  absl::StatusOr<std::vector<FrameInfo>> List() const override {
    LOCUS_ASSIGN_OR_RETURN(internal::PgPool::Lease conn, pool_.Acquire());
    LOCUS_ASSIGN_OR_RETURN(PgResult rows, conn->Exec("SELECT info FROM locus_frames", {},
                                                     "listing frames", /*binary_result=*/true));
    return DecodeInfos(rows);
  }

  // The footprint's GiST index finds the rows (ST_Intersects expands to an
  // index-usable && on the bounding boxes, then the exact test).
  absl::StatusOr<std::vector<FrameInfo>> ListOver(
      const core::Polygon2& region_world) const override {
    LOCUS_ASSIGN_OR_RETURN(internal::PgPool::Lease conn, pool_.Acquire());
    LOCUS_ASSIGN_OR_RETURN(
        PgResult rows,
        conn->Exec(
            "SELECT info FROM locus_frames WHERE ST_Intersects(footprint, ST_GeomFromText($1))",
            {PgText(PolygonWkt(region_world))}, "listing the frames over a region",
            /*binary_result=*/true));
    return DecodeInfos(rows);
  }

  // Asks the database; what it answered last when it cannot be reached.
  StoreUsage Usage() const override {
    absl::StatusOr<StoreUsage> usage = QueryUsage();
    std::lock_guard<std::mutex> lock(mu_);
    if (usage.ok()) last_usage_ = *usage;
    return last_usage_;
  }

  void WatchChanges(StoreChangeListener listener) override {
    std::lock_guard<std::mutex> lock(feed_mu_);
    feed_.reset();  // waits for a call in progress
    if (!listener) return;
    feed_ = std::make_unique<internal::PgChangeFeed>(
        pool_.conninfo(), pool_.name(), [this](int pid) { return pool_.IsOwnBackend(pid); },
        std::move(listener));
  }

  // Asks the database at most once a kContactInterval while it answers, at
  // every call after it failed: a replica that only serves maps learns of
  // an outage too (its health turns NOT_SERVING), not at its next write.
  absl::Status CheckWritable() override {
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (write_error_.ok() && absl::Now() - last_contact_ < kContactInterval) {
        return absl::OkStatus();
      }
    }
    absl::StatusOr<internal::PgPool::Lease> conn = pool_.Acquire();
    absl::Status status = conn.status();
    // A short wait: health must turn NOT_SERVING soon when the database
    // no longer answers, closed or not.
    if (status.ok()) {
      status =
          (*conn)
              ->Exec("SELECT 1", {}, "checking the database", /*binary_result=*/false, kPingTimeout)
              .status();
    }
    NoteWrite(status);
    return status;
  }

 private:
  // Stores the row unless its key is taken (newly_stored false), reclaiming
  // within the same transaction.
  absl::StatusOr<PutResult> PutRecord(const FrameInfo& info, const std::string& record) {
    LOCUS_ASSIGN_OR_RETURN(internal::PgPool::Lease conn, pool_.Acquire());
    PutResult result;
    const std::string what = absl::StrCat("storing frame ", KeyForMessage(info.key));
    LOCUS_RETURN_IF_ERROR(internal::InTransaction(*conn, [&]() -> absl::Status {
      if (!retention_.unlimited()) {
        LOCUS_RETURN_IF_ERROR(LockWrites(*conn));
        LOCUS_ASSIGN_OR_RETURN(const bool at_once, ReclaimedAtOnce(*conn, info));
        if (at_once) return ReclaimedAtOnceError(KeyForMessage(info.key), info.acquired_ns);
      }
      LOCUS_ASSIGN_OR_RETURN(PgResult inserted,
                             conn->Exec(kInsertFrame, RowParams(info, record), what));
      result.newly_stored = inserted.affected_rows() == 1;
      if (!result.newly_stored) return absl::OkStatus();
      LOCUS_RETURN_IF_ERROR(Notify(*conn, 's', {info.key}));
      return ReclaimLocked(*conn, &result.evicted);
    }));
    if (result.newly_stored) {
      result.record_bytes = record.size();
      result.received_ns = info.received_ns;
    }
    return result;
  }

  // Until the transaction ends, one writer at a time across replicas: what
  // retention decides holds until its changes are committed.
  static absl::Status LockWrites(internal::PgConnection& conn) {
    return conn
        .Exec("SELECT pg_advisory_xact_lock($1::int, $2::int)",
              {PgInt(internal::kPgLockClass), PgInt(internal::kPgFrameWriteLock)},
              "locking frame writes")
        .status();
  }

  // True for a frame older than every stored one while the stored ones fill
  // a size limit: retention would reclaim it as soon as it were stored.
  absl::StatusOr<bool> ReclaimedAtOnce(internal::PgConnection& conn, const FrameInfo& info) const {
    LOCUS_ASSIGN_OR_RETURN(
        PgResult rows,
        conn.Exec("SELECT frames, record_bytes, coalesce((SELECT"
                  " ($1::bigint, $2::numeric) < (acquired_ns, frame_id) FROM locus_frames"
                  " ORDER BY acquired_ns, frame_id LIMIT 1), false) FROM locus_frame_totals",
                  {PgInt(info.acquired_ns), PgUint(info.key.frame_id)}, "checking retention"));
    LOCUS_ASSIGN_OR_RETURN(const uint64_t frames, rows.Uint(0, 0));
    LOCUS_ASSIGN_OR_RETURN(const uint64_t bytes, rows.Uint(0, 1));
    const bool older_than_all = rows.Value(0, 2) == "t";
    return older_than_all && OutsideSizeRetention(retention_, frames, bytes);
  }

  // Reclaims what lies outside retention, by age then by size, appending
  // the keys oldest first. Runs inside a write transaction holding the write
  // lock.
  absl::Status ReclaimLocked(internal::PgConnection& conn, std::vector<FrameKey>* evicted) const {
    const std::size_t first = evicted->size();
    if (retention_.max_age_ns > 0) {
      LOCUS_ASSIGN_OR_RETURN(PgResult aged, conn.Exec(kReclaimByAge, {PgInt(retention_.max_age_ns)},
                                                      "reclaiming by age"));
      LOCUS_RETURN_IF_ERROR(AppendReclaimed(aged, evicted));
    }
    if (retention_.max_frames > 0 || retention_.max_bytes > 0) {
      for (uint64_t window = kFirstReclaimWindow;; window *= 2) {
        LOCUS_ASSIGN_OR_RETURN(
            PgResult sized,
            conn.Exec(kReclaimBySize,
                      {PgUint(retention_.max_frames), PgUint(retention_.max_bytes), PgUint(window)},
                      "reclaiming by size"));
        LOCUS_RETURN_IF_ERROR(AppendReclaimed(sized, evicted));
        if (static_cast<uint64_t>(sized.rows()) < window) break;
      }
    }
    return Notify(conn, 'r', std::vector<FrameKey>(evicted->begin() + first, evicted->end()));
  }

  // Tells the other replicas (PgChangeFeed) of the keys, on COMMIT.
  static absl::Status Notify(internal::PgConnection& conn, char kind,
                             const std::vector<FrameKey>& keys) {
    for (const FrameKey& key : keys) {
      LOCUS_RETURN_IF_ERROR(conn.Exec("SELECT pg_notify($1, $2)",
                                      {PgText(internal::kPgFramesChannel),
                                       PgText(internal::PgChangePayload(kind, key))},
                                      "notifying the other replicas")
                                .status());
    }
    return absl::OkStatus();
  }

  absl::StatusOr<StoreUsage> QueryUsage() const {
    LOCUS_ASSIGN_OR_RETURN(internal::PgPool::Lease conn, pool_.Acquire());
    LOCUS_ASSIGN_OR_RETURN(
        PgResult rows,
        conn->Exec("SELECT frames, record_bytes FROM locus_frame_totals", {}, "counting frames"));
    LOCUS_ASSIGN_OR_RETURN(const uint64_t frames, rows.Uint(0, 0));
    LOCUS_ASSIGN_OR_RETURN(const uint64_t bytes, rows.Uint(0, 1));
    return StoreUsage{frames, bytes};
  }

  // Remembers whether the database took the last write: a refusal of the
  // frame itself (bad input, duplicate key) is not a failure to write.
  void NoteWrite(const absl::Status& status) {
    const bool cannot_write = absl::IsUnavailable(status) || absl::IsResourceExhausted(status) ||
                              absl::IsInternal(status) || absl::IsAborted(status);
    std::lock_guard<std::mutex> lock(mu_);
    if (status.ok()) {
      write_error_ = absl::OkStatus();
      last_contact_ = absl::Now();
    } else if (cannot_write) {
      write_error_ = status;
    }
  }

  const RetentionPolicy retention_;
  const ReceiveClock clock_;
  mutable internal::PgPool pool_;
  mutable std::mutex mu_;
  mutable StoreUsage last_usage_;  // guarded by mu_
  absl::Status write_error_;       // guarded by mu_
  absl::Time last_contact_;        // guarded by mu_: the database's last answer
  std::mutex feed_mu_;
  std::unique_ptr<internal::PgChangeFeed> feed_;  // guarded by feed_mu_; goes before pool_
};

}  // namespace

absl::StatusOr<std::unique_ptr<FrameStore>> OpenPostgresFrameStore(const std::string& conninfo,
                                                                   const RetentionPolicy& retention,
                                                                   ReceiveClock clock) {
  LOCUS_RETURN_IF_ERROR(ValidateRetentionPolicy(retention));
  auto store = std::make_unique<PostgresFrameStore>(conninfo, retention, std::move(clock));
  LOCUS_RETURN_IF_ERROR(store->Open());
  return store;
}

}  // namespace locus::storage
