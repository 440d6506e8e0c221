#ifndef LOCUS_TESTS_CLIENT_FAKE_TERRAIN_MAP_SERVICE_H_
#define LOCUS_TESTS_CLIENT_FAKE_TERRAIN_MAP_SERVICE_H_

// A scriptable in-process TerrainMapService for the client's and bridge's
// tests: it stores frame keys, acks them (duplicate on a re-send) and can be
// told to refuse, push back, stall, mis-ack or drop the stream for chosen
// frames. Not the real server: that one is tested in tests/server and
// tests/integration.

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "core/range_frame.h"
#include "grpcpp/grpcpp.h"
#include "locus/v1/terrain_map_service.grpc.pb.h"

namespace locus::testing {

class FakeTerrainMapService final : public v1::TerrainMapService::Service {
 public:
  // What the service does with a frame id (once each, unless noted).
  enum class Script {
    kRefuse,          // every time: ack INVALID_ARGUMENT "range_counts: ..."
    kCannotWrite,     // every time: ack UNAVAILABLE "the store cannot write: ..."
    kPushBackOnce,    // ack RESOURCE_EXHAUSTED, then normal
    kDropStreamOnce,  // store the frame, then end the stream UNAVAILABLE without an ack
    kStallOnce,       // no ack until the client cancels
    kWrongKeyOnce,    // ack another frame id
  };

  void SetScript(uint64_t frame_id, Script script) {
    std::lock_guard<std::mutex> lock(mutex_);
    scripts_[frame_id] = script;
  }
  void SetMapReply(v1::ElevationMap map) {
    std::lock_guard<std::mutex> lock(mutex_);
    map_reply_ = std::move(map);
  }
  void SetMapError(grpc::Status status) {
    std::lock_guard<std::mutex> lock(mutex_);
    map_error_ = std::move(status);
  }
  // The next `count` map calls fail with `status`, then SetMapError's answer.
  void FailNextMaps(int count, grpc::Status status) {
    std::lock_guard<std::mutex> lock(mutex_);
    transient_map_failures_ = count;
    transient_map_error_ = std::move(status);
  }
  int map_calls() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return map_calls_;
  }

  // Every frame received, in order, re-sends included.
  std::vector<uint64_t> received() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return received_;
  }
  std::set<std::pair<std::string, uint64_t>> stored() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return stored_;
  }
  int streams() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return streams_;
  }
  v1::MapRequest last_map_request() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_map_request_;
  }

  grpc::Status StreamFrames(grpc::ServerContext* context,
                            grpc::ServerReaderWriter<v1::FrameAck, v1::Frame>* stream) override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++streams_;
    }
    v1::Frame frame;
    while (stream->Read(&frame)) {
      v1::FrameAck ack;
      ack.set_source_id(frame.source_id());
      ack.set_frame_id(frame.frame_id());
      bool drop = false;
      bool stall = false;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        received_.push_back(frame.frame_id());
        auto script = scripts_.find(frame.frame_id());
        const bool scripted = script != scripts_.end();
        const Script what = scripted ? script->second : Script::kRefuse;
        if (scripted && what != Script::kRefuse && what != Script::kCannotWrite) {
          scripts_.erase(script);
        }
        if (scripted && what == Script::kCannotWrite) {
          ack.mutable_status()->set_code(grpc::StatusCode::UNAVAILABLE);
          ack.mutable_status()->set_message("the store cannot write: File too large");
        } else if (scripted && what == Script::kRefuse) {
          ack.mutable_status()->set_code(grpc::StatusCode::INVALID_ARGUMENT);
          ack.mutable_status()->set_message("range_counts: 3 samples, expected 65536");
        } else if (scripted && what == Script::kPushBackOnce) {
          ack.mutable_status()->set_code(grpc::StatusCode::RESOURCE_EXHAUSTED);
          ack.mutable_status()->set_message("ingest queue full");
        } else if (scripted && what == Script::kStallOnce) {
          stall = true;
        } else if (scripted && what == Script::kWrongKeyOnce) {
          ack.set_frame_id(frame.frame_id() + 1000);
        } else {
          const bool inserted = stored_.emplace(frame.source_id(), frame.frame_id()).second;
          ack.set_duplicate(!inserted);
          drop = scripted && what == Script::kDropStreamOnce;
        }
      }
      if (drop) return grpc::Status(grpc::StatusCode::UNAVAILABLE, "store restarting");
      if (stall) {
        while (!context->IsCancelled()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
        return grpc::Status(grpc::StatusCode::CANCELLED, "cancelled");
      }
      if (!stream->Write(ack)) break;
    }
    return grpc::Status::OK;
  }

  grpc::Status GetElevationMap(grpc::ServerContext*, const v1::MapRequest* request,
                               v1::ElevationMap* reply) override {
    std::lock_guard<std::mutex> lock(mutex_);
    last_map_request_ = *request;
    ++map_calls_;
    if (transient_map_failures_ > 0) {
      --transient_map_failures_;
      return transient_map_error_;
    }
    if (!map_error_.ok()) return map_error_;
    *reply = map_reply_;
    return grpc::Status::OK;
  }

  grpc::Status GetStats(grpc::ServerContext*, const v1::StatsRequest*, v1::Stats* reply) override {
    std::lock_guard<std::mutex> lock(mutex_);
    reply->set_frames_stored(stored_.size());
    reply->set_images_acquired(received_.size());
    return grpc::Status::OK;
  }

 private:
  mutable std::mutex mutex_;
  std::map<uint64_t, Script> scripts_;
  std::vector<uint64_t> received_;
  std::set<std::pair<std::string, uint64_t>> stored_;
  int streams_ = 0;
  v1::ElevationMap map_reply_;
  grpc::Status map_error_ = grpc::Status::OK;
  int transient_map_failures_ = 0;
  grpc::Status transient_map_error_ = grpc::Status::OK;
  int map_calls_ = 0;
  v1::MapRequest last_map_request_;
};

// The fake behind an in-process channel (no port).
class FakeServer {
 public:
  FakeServer() {
    grpc::ServerBuilder builder;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port_);
    builder.RegisterService(&service_);
    server_ = builder.BuildAndStart();
  }
  ~FakeServer() { server_->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2)); }

  FakeTerrainMapService& service() { return service_; }
  // Its loopback TCP address, for clients that Connect() (retry policy,
  // channel arguments).
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  std::shared_ptr<grpc::Channel> channel() {
    grpc::ChannelArguments args;
    return server_->InProcessChannel(args);
  }

 private:
  FakeTerrainMapService service_;
  std::unique_ptr<grpc::Server> server_;
  int port_ = 0;
};

// A 2 x 2 frame that passes validation, for upload tests where the
// pixels do not matter: source "test", acquired at frame_id seconds.
inline core::RangeFrame SmallFrame(uint64_t frame_id) {
  core::RangeFrame frame;
  frame.source_id = "test";
  frame.frame_id = frame_id;
  frame.acquired_ns = 1'000'000'000 * static_cast<int64_t>(frame_id);
  frame.scanner.rows = 2;
  frame.scanner.cols = 2;
  frame.range_counts = {100, 200, 300, 400};
  frame.reflectance = {1000, 1000, 1000, 0};
  return frame;
}

}  // namespace locus::testing

#endif  // LOCUS_TESTS_CLIENT_FAKE_TERRAIN_MAP_SERVICE_H_
