// A RocksDB store whose directory stops taking writes, in-process: the test
// lowers its own file-size limit (RLIMIT_FSIZE, as `prlimit --fsize=1`
// would), so every write to the store's files fails with EFBIG ("File too
// large"), the failed log write RocksDB never resumes from, then lifts it.
// While writes fail, Puts are refused naming the cause, CheckWritable says
// so, and what the store holds stays readable; once the directory takes
// writes, the first CheckWritable brings the store back (it reopens the
// database) and Puts succeed again, in the same process. Nothing acked is
// lost, and a store that never recovered still closes cleanly. What RocksDB
// itself logs about the failure is the program's log: JSON lines under
// --log_format=json.

#include <sys/resource.h>
#include <unistd.h>

#include <csignal>
#include <memory>
#include <string>
#include <thread>

#include "absl/strings/str_split.h"
#include "gmock/gmock.h"
#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "gtest/gtest.h"
#include "program/logging.h"
#include "storage/frame_store.h"
#include "storage/rocksdb_frame_store.h"
#include "tests/storage/stored_frames.h"
#include "tests/storage/temp_dir.h"
#include "tests/support/status_matchers.h"

namespace locus::storage {
namespace {

using ::locus::testing::ExpectSameFrame;
using ::locus::testing::IsOk;
using ::locus::testing::MakeStoredFrame;
using ::locus::testing::StatusIs;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::SizeIs;

// Every write of this process to a file past its first byte fails while
// an instance lives (the soft limit; the hard one is kept).
class FileSizeLimit {
 public:
  FileSizeLimit() {
    // A write past the limit also raises SIGXFSZ, which would end the test.
    std::signal(SIGXFSZ, SIG_IGN);
    EXPECT_EQ(::getrlimit(RLIMIT_FSIZE, &saved_), 0);
    struct rlimit limit = saved_;
    limit.rlim_cur = 1;
    EXPECT_EQ(::setrlimit(RLIMIT_FSIZE, &limit), 0);
  }
  ~FileSizeLimit() { ::setrlimit(RLIMIT_FSIZE, &saved_); }
  FileSizeLimit(const FileSizeLimit&) = delete;
  FileSizeLimit& operator=(const FileSizeLimit&) = delete;

 private:
  struct rlimit saved_ = {};
};

// What this process writes to stderr while an instance lives, through a
// pipe (a file would not take it past RLIMIT_FSIZE).
class StderrCapture {
 public:
  StderrCapture() {
    EXPECT_EQ(::pipe(pipe_), 0);
    saved_ = ::dup(STDERR_FILENO);
    ::dup2(pipe_[1], STDERR_FILENO);
    reader_ = std::thread([this] {
      char buffer[4096];
      for (ssize_t n; (n = ::read(pipe_[0], buffer, sizeof(buffer))) > 0;) text_.append(buffer, n);
    });
  }
  ~StderrCapture() { Stop(); }
  StderrCapture(const StderrCapture&) = delete;
  StderrCapture& operator=(const StderrCapture&) = delete;

  // Restores stderr; what was written meanwhile.
  const std::string& Stop() {
    if (reader_.joinable()) {
      std::fflush(stderr);
      ::dup2(saved_, STDERR_FILENO);
      ::close(saved_);
      ::close(pipe_[1]);
      reader_.join();
      ::close(pipe_[0]);
    }
    return text_;
  }

 private:
  int pipe_[2] = {-1, -1};
  int saved_ = -1;
  std::thread reader_;
  std::string text_;
};

std::string StringField(const google::protobuf::Struct& line, const std::string& key) {
  const auto it = line.fields().find(key);
  return it == line.fields().end() ? "" : it->second.string_value();
}

core::PreprocessedFrame Frame(uint64_t frame_id) {
  return MakeStoredFrame("s", frame_id, static_cast<int64_t>(frame_id) * 1'000'000'000, 64, 64,
                         static_cast<uint32_t>(frame_id));
}

TEST(RocksDbWriteFailureTest, PutsResumeInProcessOnceTheDirectoryTakesWritesAndNothingAckedIsLost) {
  testing::TempDir dir;
  absl::StatusOr<std::unique_ptr<FrameStore>> store = OpenRocksDbFrameStore(dir.path());
  ASSERT_THAT(store, IsOk());
  ASSERT_THAT((*store)->Put(Frame(1)), IsOk());
  {
    FileSizeLimit failing;
    // Retried many times: every refusal names the cause, none aborts.
    for (int attempt = 0; attempt < 20; ++attempt) {
      EXPECT_THAT((*store)->Put(Frame(2)).status(),
                  StatusIs(absl::StatusCode::kUnavailable,
                           AllOf(HasSubstr("the store cannot write"), HasSubstr("File too large"))))
          << attempt;
      EXPECT_FALSE((*store)->CheckWritable().ok()) << attempt;
    }
    // Reads go on meanwhile.
    absl::StatusOr<core::PreprocessedFrame> first = (*store)->Get({"s", 1});
    ASSERT_THAT(first, IsOk());
    ExpectSameFrame(*first, Frame(1));
    absl::StatusOr<std::vector<FrameInfo>> listed = (*store)->List();
    ASSERT_THAT(listed, IsOk());
    EXPECT_THAT(*listed, SizeIs(1));
  }
  // The first check after the directory takes writes recovers the store.
  EXPECT_THAT((*store)->CheckWritable(), IsOk());
  for (uint64_t id : {2, 3}) {
    absl::StatusOr<PutResult> put = (*store)->Put(Frame(id));
    ASSERT_THAT(put, IsOk()) << id;
    EXPECT_TRUE(put->newly_stored) << id;
  }
  absl::StatusOr<PutResult> again = (*store)->Put(Frame(1));
  ASSERT_THAT(again, IsOk());
  EXPECT_FALSE(again->newly_stored) << "frame 1 is still stored after the reopening";

  store->reset();
  absl::StatusOr<std::unique_ptr<FrameStore>> reopened = OpenRocksDbFrameStore(dir.path());
  ASSERT_THAT(reopened, IsOk());
  EXPECT_EQ((*reopened)->Usage().frames, 3u);
  for (uint64_t id : {1, 2, 3}) {
    absl::StatusOr<core::PreprocessedFrame> frame = (*reopened)->Get({"s", id});
    ASSERT_THAT(frame, IsOk()) << id;
    ExpectSameFrame(*frame, Frame(id));
  }
}

TEST(RocksDbWriteFailureTest, AStoreThatNeverRecoveredClosesAndReopensWithEveryAckedFrame) {
  testing::TempDir dir;
  {
    absl::StatusOr<std::unique_ptr<FrameStore>> store = OpenRocksDbFrameStore(dir.path());
    ASSERT_THAT(store, IsOk());
    ASSERT_THAT((*store)->Put(Frame(1)), IsOk());
    FileSizeLimit failing;
    EXPECT_FALSE((*store)->Put(Frame(2)).ok());
    EXPECT_FALSE((*store)->CheckWritable().ok());
    store->reset();  // closed while writes still fail
  }
  absl::StatusOr<std::unique_ptr<FrameStore>> reopened = OpenRocksDbFrameStore(dir.path());
  ASSERT_THAT(reopened, IsOk());
  EXPECT_EQ((*reopened)->Usage().frames, 1u);
  EXPECT_THAT((*reopened)->Get({"s", 1}), IsOk());
  EXPECT_THAT((*reopened)->Put(Frame(2)), IsOk());
}

TEST(RocksDbWriteFailureTest, RocksDbsOwnLogLinesAreJsonEventsUnderJsonLogging) {
  testing::TempDir dir;
  program::InitLogging("locus-test", program::LogFormat::kJson, program::LogLevel::kInfo);
  std::string log;
  {
    StderrCapture capture;
    {
      absl::StatusOr<std::unique_ptr<FrameStore>> store = OpenRocksDbFrameStore(dir.path());
      ASSERT_THAT(store, IsOk());
      ASSERT_THAT((*store)->Put(Frame(1)), IsOk());
      {
        FileSizeLimit failing;  // RocksDB logs the failed log write (an error)
        EXPECT_FALSE((*store)->Put(Frame(2)).ok());
        EXPECT_FALSE((*store)->CheckWritable().ok());
      }
      EXPECT_THAT((*store)->CheckWritable(), IsOk());  // the store logs its reopening
    }
    log = capture.Stop();
  }
  program::InitLogging("locus-test", program::LogFormat::kText, program::LogLevel::kInfo);

  int rocksdb_lines = 0;
  int store_lines = 0;
  for (absl::string_view line : absl::StrSplit(log, '\n', absl::SkipEmpty())) {
    google::protobuf::Struct parsed;
    ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(std::string(line), &parsed).ok())
        << "not JSON: " << line;
    EXPECT_EQ(StringField(parsed, "program"), "locus-test") << line;
    EXPECT_FALSE(StringField(parsed, "level").empty()) << line;
    EXPECT_FALSE(StringField(parsed, "message").empty()) << line;
    const std::string event = StringField(parsed, "event");
    rocksdb_lines += event == "rocksdb";
    store_lines += event == "store_reopened";
  }
  EXPECT_GT(rocksdb_lines, 0) << log;
  EXPECT_EQ(store_lines, 1) << log;
}

}  // namespace
}  // namespace locus::storage
