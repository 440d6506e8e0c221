// The bridge's spool killed with SIGKILL at any instant
// (sensor_bridge/bridge/frame_spool.h): a child process runs an on-disk
// spool as the bridge does, with a stand-in server that keeps what it
// stores in a ledger file, and is killed after a random delay, 60
// times in a row on the same spool. After each kill the reopened spool's
// totals must add up (taken = acked + refused + dropped + damaged +
// waiting), every position of the source must have been taken exactly once,
// and its acked total must be the frames the server stored that are not
// waiting to be sent again: nothing lost uncounted, nothing counted twice.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <set>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "proto/conversions.h"
#include "sensor_bridge/bridge/frame_spool.h"
#include "tests/client/fake_terrain_map_service.h"
#include "tests/client/spool_frames.h"
#include "tests/storage/temp_dir.h"
#include "tests/support/status_matchers.h"

namespace locus::bridge {
namespace {

using ::locus::testing::FrameBytes;
using ::locus::testing::IsOk;
using ::locus::testing::Wire;

// The frame ids the stand-in server stored (one a line; a frame stored
// twice appears twice).
std::multiset<uint64_t> Ledger(const std::string& path) {
  std::multiset<uint64_t> ids;
  std::ifstream in(path);
  for (uint64_t id; in >> id;) ids.insert(id);
  return ids;
}

// The bridge's two threads' work in one loop, until killed: one frame
// delivered for each two taken from the source (so the spool, three frames
// of room, fills and drops), every fifth frame refused by the server, the
// others stored in the ledger (an O_APPEND write, which a kill does not
// undo) before the spool hears of the ack.
[[noreturn]] void RunBridgeUntilKilled(const SpoolOptions& options, const std::string& ledger) {
  absl::StatusOr<std::unique_ptr<FrameSpool>> opened = FrameSpool::Open(options);
  if (!opened.ok()) _exit(3);
  FrameSpool& spool = **opened;
  std::multiset<uint64_t> stored = Ledger(ledger);
  std::FILE* server = std::fopen(ledger.c_str(), "a");
  int64_t position = spool.resume_position();
  while (true) {
    // Delivery first, as a restarted bridge sends its oldest frame first:
    // the one stored whose ack died with the last child is acked again
    // (duplicate) before an append could drop it for room.
    if (spool.counters().waiting > 0) {
      std::optional<SpoolEntry> entry = spool.TakeNext();
      if (!entry.has_value()) _exit(5);
      const uint64_t id = entry->frame.frame_id();
      if (id % 5 == 0) {
        if (!spool.Refuse(entry->seq).ok()) _exit(6);
      } else {
        const bool duplicate = stored.count(id) > 0;
        std::fprintf(server, "%lu\n", static_cast<unsigned long>(id));
        std::fflush(server);
        stored.insert(id);
        if (!spool.Ack(entry->seq, duplicate).ok()) _exit(7);
      }
    }
    for (int i = 0; i < 2; ++i, ++position) {
      if (!spool.Append(Wire(position + 1), position).ok()) _exit(4);
    }
  }
}

// What a kill left between two writes, read from the spool's files before
// it is reopened.
struct CrashWindows {
  int spooled_uncounted = 0;  // frame files newer than the state's taken_through
  int left_unremoved = 0;     // files the state names removed, still there
};

CrashWindows WindowsHit(const std::string& dir) {
  CrashWindows hit;
  std::ifstream state(dir + "/LOCUS-SPOOL");
  uint64_t taken_through = 0;
  std::set<uint64_t> removed;
  for (std::string field; state >> field;) {
    if (field == "source") {
      std::getline(state, field);
      continue;
    }
    uint64_t value = 0;
    state >> value;
    if (field == "taken_through") taken_through = value;
    if (field == "removed") removed.insert(value);
  }
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(dir + "/frames", error)) {
    if (entry.path().extension() != ".frame") continue;
    const uint64_t seq = std::stoull(entry.path().stem().string(), nullptr, 16);
    hit.spooled_uncounted += seq > taken_through;
    hit.left_unremoved += removed.count(seq);
  }
  return hit;
}

TEST(FrameSpoolKill, KilledAtRandomInstantsItsTotalsAddUpAndNoFrameIsCountedTwiceOrLost) {
  testing::TempDir dir;
  const SpoolOptions options{
      .dir = dir.path() + "/spool", .max_bytes = 3 * FrameBytes(), .source_key = "sim a"};
  const std::string ledger = dir.path() + "/server-ledger";
  std::ofstream(ledger).flush();
  std::mt19937_64 random(9);
  constexpr int kKills = 60;
  SpoolCounters last;
  int spooled_uncounted = 0, left_unremoved = 0;
  for (int kill = 1; kill <= kKills; ++kill) {
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) RunBridgeUntilKilled(options, ledger);
    // An append is four fsyncs, an ack two (about 12 ms each here): up to
    // 250 ms reaches every step of a few rounds.
    usleep(std::uniform_int_distribution<useconds_t>(0, 250'000)(random));
    ASSERT_EQ(::kill(child, SIGKILL), 0);
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFSIGNALED(status)) << "the child ended by itself, code " << WEXITSTATUS(status);
    const CrashWindows hit = WindowsHit(options.dir);
    spooled_uncounted += hit.spooled_uncounted;
    left_unremoved += hit.left_unremoved;

    absl::StatusOr<std::unique_ptr<FrameSpool>> spool = FrameSpool::Open(options);
    ASSERT_THAT(spool, IsOk());
    const SpoolCounters c = (*spool)->counters();
    const SpoolTotals& t = c.totals;
    ASSERT_EQ(t.taken, t.acked + t.refused + t.dropped + t.damaged + c.waiting) << "kill " << kill;
    // Each position of the source spooled once: none repeated, none skipped.
    ASSERT_EQ(t.taken, (*spool)->resume_position()) << "kill " << kill;
    EXPECT_EQ(t.damaged, 0);
    // Acked = stored by the server and not waiting to be sent again (a frame
    // stored just before the kill, its ack not yet counted, is re-sent).
    std::set<uint64_t> waiting;
    for (int64_t i = 0; i < c.waiting; ++i) {
      std::optional<SpoolEntry> entry = (*spool)->TakeNext();
      ASSERT_TRUE(entry.has_value());
      waiting.insert(entry->frame.frame_id());
    }
    // Each frame stored and no longer waiting was counted acked once, on its
    // last store (the earlier ones' acks died with a child): a duplicate
    // when the server had it before.
    const std::multiset<uint64_t> stored = Ledger(ledger);
    int64_t delivered = 0, stored_twice = 0;
    for (auto it = stored.begin(); it != stored.end(); it = stored.upper_bound(*it)) {
      if (waiting.count(*it) > 0) continue;
      ++delivered;
      stored_twice += stored.count(*it) > 1;
    }
    ASSERT_EQ(t.acked, delivered) << "kill " << kill;
    ASSERT_EQ(t.duplicates, stored_twice) << "kill " << kill;
    last = c;
  }
  std::printf(
      "kills between a frame file's rename and the state counting it: %d; between the "
      "state counting a frame gone and its unlink: %d\n",
      spooled_uncounted, left_unremoved);
  std::printf(
      "after %d kills: %ld taken, %ld acked (%ld duplicates), %ld refused, %ld dropped, %ld "
      "damaged, %ld waiting\n",
      kKills, static_cast<long>(last.totals.taken), static_cast<long>(last.totals.acked),
      static_cast<long>(last.totals.duplicates), static_cast<long>(last.totals.refused),
      static_cast<long>(last.totals.dropped), static_cast<long>(last.totals.damaged),
      static_cast<long>(last.waiting));
  EXPECT_GT(last.totals.dropped, 0);
  EXPECT_GT(last.totals.refused, 0);
}

}  // namespace
}  // namespace locus::bridge
