#include "tests/server/rover_fleet.h"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <utility>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "tests/server/server_test_util.h"
#include "tests/server/test_frames.h"

namespace locus::server::testing {
namespace {

using Clock = std::chrono::steady_clock;

double MsBetween(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration<double, std::milli>(to - from).count();
}

std::vector<v1::Frame> RoverFrames(int rover, const RoverFleetOptions& options) {
  std::vector<v1::Frame> frames;
  frames.reserve(options.frames_per_rover);
  for (int i = 0; i < options.frames_per_rover; ++i) {
    frames.push_back(MakePlaneFrameProto({
        .source_id = absl::StrCat("rover-", rover),
        .frame_id = static_cast<uint64_t>(i + 1),
        .acquired_ns = 1'000'000'000 + int64_t{i} * 500'000'000,
        .body_position_m = Eigen::Vector3d(1000.0 * (rover + 1) + 0.1 * i, 0.0, 1.0),
        .rows = options.image_size,
        .cols = options.image_size,
    }));
  }
  return frames;
}

// What one rover's stream saw.
struct RoverOutcome {
  int acked_ok = 0;
  int max_backlog = 0;
  std::vector<double> latency_ms;
  std::vector<std::string> errors;
};

RoverOutcome StreamRover(v1::TerrainMapService::Stub& stub, int rover,
                         const std::vector<v1::Frame>& frames, Clock::time_point start,
                         double rate_hz) {
  RoverOutcome outcome;
  const auto period = std::chrono::duration<double>(1.0 / rate_hz);
  std::vector<Clock::time_point> due(frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    due[i] = start + std::chrono::duration_cast<Clock::duration>(period * static_cast<double>(i));
  }
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() +
                       std::chrono::duration_cast<std::chrono::seconds>(period * frames.size()) +
                       std::chrono::seconds(60));
  std::unique_ptr<grpc::ClientReaderWriter<v1::Frame, v1::FrameAck>> stream =
      stub.StreamFrames(&context);
  std::atomic<int> acked = 0;
  absl::Mutex mutex;
  std::thread reader([&] {
    v1::FrameAck ack;
    while (stream->Read(&ack)) {
      const Clock::time_point now = Clock::now();
      const uint64_t index = ack.frame_id() - 1;
      absl::MutexLock lock(&mutex);
      if (index < due.size()) outcome.latency_ms.push_back(MsBetween(due[index], now));
      if (ack.status().code() == 0) {
        ++outcome.acked_ok;
      } else {
        outcome.errors.push_back(absl::StrCat("rover-", rover, " frame ", ack.frame_id(), ": ",
                                              ack.status().code(), " ", ack.status().message()));
      }
      ++acked;
    }
  });
  for (std::size_t i = 0; i < frames.size(); ++i) {
    std::this_thread::sleep_until(due[i]);
    // Due now: this frame and every earlier one not acked yet.
    const int backlog = static_cast<int>(i) + 1 - acked.load();
    outcome.max_backlog = std::max(outcome.max_backlog, backlog);
    if (!stream->Write(frames[i])) break;
  }
  stream->WritesDone();
  reader.join();
  const grpc::Status status = stream->Finish();
  if (!status.ok()) {
    outcome.errors.push_back(absl::StrCat("rover-", rover, " stream: ", status.error_code(), " ",
                                          status.error_message()));
  }
  return outcome;
}

}  // namespace

RoverFleetResult RunRoverFleet(const std::shared_ptr<grpc::Channel>& channel,
                               const RoverFleetOptions& options) {
  std::vector<std::vector<v1::Frame>> frames;
  for (int rover = 0; rover < options.rovers; ++rover) {
    frames.push_back(RoverFrames(rover, options));
  }
  std::unique_ptr<v1::TerrainMapService::Stub> stub = v1::TerrainMapService::NewStub(channel);
  std::vector<RoverOutcome> outcomes(options.rovers);
  std::vector<std::thread> threads;
  // The rovers' scanners are not in step: each starts a fraction of a
  // period after the last.
  const Clock::time_point start = Clock::now() + std::chrono::milliseconds(50);
  for (int rover = 0; rover < options.rovers; ++rover) {
    const Clock::time_point offset =
        start + std::chrono::duration_cast<Clock::duration>(
                    std::chrono::duration<double>(rover / (options.rate_hz * options.rovers)));
    threads.emplace_back([&, rover, offset] {
      outcomes[rover] = StreamRover(*stub, rover, frames[rover], offset, options.rate_hz);
    });
  }
  for (std::thread& thread : threads) thread.join();
  RoverFleetResult result;
  result.frames_due = options.rovers * options.frames_per_rover;
  for (RoverOutcome& outcome : outcomes) {
    result.frames_acked_ok += outcome.acked_ok;
    result.max_backlog = std::max(result.max_backlog, outcome.max_backlog);
    result.ack_latency_ms.insert(result.ack_latency_ms.end(), outcome.latency_ms.begin(),
                                 outcome.latency_ms.end());
    result.errors.insert(result.errors.end(), outcome.errors.begin(), outcome.errors.end());
  }
  return result;
}

MapLoad::MapLoad(const std::shared_ptr<grpc::Channel>& channel, v1::MapRequest request, int callers)
    : stub_(v1::TerrainMapService::NewStub(channel)), request_(std::move(request)) {
  for (int i = 0; i < callers; ++i) threads_.emplace_back([this] { Run(); });
}

MapLoad::~MapLoad() { Stop(); }

void MapLoad::Stop() {
  stopping_ = true;
  for (std::thread& thread : threads_) {
    if (thread.joinable()) thread.join();
  }
}

void MapLoad::Run() {
  while (!stopping_) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
    v1::ElevationMap map;
    const grpc::Status status = stub_->GetElevationMap(&context, request_, &map);
    if (status.ok()) {
      ++served_;
      continue;
    }
    int64_t pushback_ms = 0;
    const auto& trailers = context.GetServerTrailingMetadata();
    const auto it = trailers.find("grpc-retry-pushback-ms");
    if (status.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED && it != trailers.end() &&
        absl::SimpleAtoi(std::string(it->second.data(), it->second.size()), &pushback_ms)) {
      ++refused_;
    } else {
      ++failed_;
      pushback_ms = 10;  // no spinning on an error
    }
    std::this_thread::sleep_for(
        std::chrono::milliseconds(std::clamp<int64_t>(pushback_ms, 1, 200)));
  }
}

v1::MapRequest FineFrontSquareMapRequest() {
  v1::MapRequest request = ParseText<v1::MapRequest>(kFrontSquareMapRequest);
  request.set_resolution_m(0.01);
  return request;
}

std::vector<ThreadNice> ThreadsOfThisProcess() {
  std::vector<ThreadNice> threads;
  for (const auto& entry : std::filesystem::directory_iterator("/proc/self/task")) {
    int tid = 0;
    if (!absl::SimpleAtoi(entry.path().filename().string(), &tid)) continue;
    ThreadNice thread;
    std::ifstream comm(entry.path() / "comm");
    std::getline(comm, thread.name);
    errno = 0;
    const int nice = getpriority(PRIO_PROCESS, static_cast<id_t>(tid));
    if (errno != 0) continue;  // the thread has ended
    thread.nice = nice;
    threads.push_back(std::move(thread));
  }
  return threads;
}

double Quantile(std::vector<double> values, double fraction) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const std::size_t rank =
      static_cast<std::size_t>(std::ceil(fraction * static_cast<double>(values.size())));
  return values[std::clamp<std::size_t>(rank, 1, values.size()) - 1];
}

}  // namespace locus::server::testing
