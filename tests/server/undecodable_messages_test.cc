// Messages that do not parse as the method's request, sent as raw bytes
// with grpc::GenericStub: every method answers INVALID_ARGUMENT with a
// message naming what was expected, and a stream keeps what came before.

#include <memory>
#include <string>
#include <vector>

#include "absl/synchronization/notification.h"
#include "gmock/gmock.h"
#include "grpcpp/generic/generic_stub.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "locus/v1/terrain_map_service.grpc.pb.h"
#include "server/locus_server.h"
#include "tests/server/test_frames.h"
#include "tests/support/status_matchers.h"

namespace locus::server {
namespace {

using ::locus::testing::IsOk;
using ::testing::HasSubstr;
using testing::MakePlaneFrameProto;
using ::testing::Not;
using testing::PlaneFrameOptions;
using ::testing::SizeIs;

// 'n' is field 13 with wire type 6, which does not exist: no message parses it.
constexpr char kGarbage[] = "not a protobuf message";

grpc::ByteBuffer Bytes(const std::string& bytes) {
  grpc::Slice slice(bytes);
  return grpc::ByteBuffer(&slice, 1);
}

// A StreamFrames call over raw messages: writes them one by one, then
// half-closes, and collects the acks and the call's status.
class RawFrameStream final : public grpc::ClientBidiReactor<grpc::ByteBuffer, grpc::ByteBuffer> {
 public:
  RawFrameStream(grpc::GenericStub* stub, std::vector<std::string> messages) {
    for (const std::string& message : messages) messages_.push_back(Bytes(message));
    context_.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
    stub->PrepareBidiStreamingCall(&context_, "/locus.v1.TerrainMapService/StreamFrames",
                                   grpc::StubOptions(), this);
    StartRead(&incoming_);
    WriteNext();
    StartCall();
  }

  void OnWriteDone(bool ok) override {
    if (ok) {
      WriteNext();
    } else {
      StartWritesDone();
    }
  }
  void OnReadDone(bool ok) override {
    if (!ok) return;
    v1::FrameAck ack;
    std::vector<grpc::Slice> slices;
    ASSERT_TRUE(incoming_.Dump(&slices).ok());
    std::string bytes;
    for (const grpc::Slice& slice : slices) bytes.append(slice.begin(), slice.end());
    EXPECT_TRUE(ack.ParseFromString(bytes));
    acks_.push_back(ack);
    StartRead(&incoming_);
  }
  void OnDone(const grpc::Status& status) override {
    status_ = status;
    done_.Notify();
  }

  // Blocks until the call is over.
  const grpc::Status& Await() {
    done_.WaitForNotification();
    return status_;
  }
  const std::vector<v1::FrameAck>& acks() const { return acks_; }

 private:
  void WriteNext() {
    if (next_ == messages_.size()) {
      StartWritesDone();
      return;
    }
    StartWrite(&messages_[next_++]);
  }

  grpc::ClientContext context_;
  std::vector<grpc::ByteBuffer> messages_;
  std::size_t next_ = 0;
  grpc::ByteBuffer incoming_;
  std::vector<v1::FrameAck> acks_;
  grpc::Status status_;
  absl::Notification done_;
};

class UndecodableMessagesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ServerOptions options;
    options.listen_address = "";
    options.store_spec = "memory";
    absl::StatusOr<std::unique_ptr<LocusServer>> server = LocusServer::Start(options);
    ASSERT_THAT(server, IsOk());
    server_ = *std::move(server);
    generic_ = std::make_unique<grpc::GenericStub>(server_->InProcessChannel());
  }

  // A unary call of `method` (its name only) with `request` as the bytes.
  grpc::Status RawUnaryCall(const std::string& method, const std::string& request) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
    const grpc::ByteBuffer request_bytes = Bytes(request);
    grpc::ByteBuffer response;
    grpc::Status status;
    absl::Notification done;
    generic_->UnaryCall(&context, "/locus.v1.TerrainMapService/" + method, grpc::StubOptions(),
                        &request_bytes, &response, [&](grpc::Status s) {
                          status = std::move(s);
                          done.Notify();
                        });
    done.WaitForNotification();
    return status;
  }

  // The first message of a server-streaming call of `method`, and its status.
  grpc::Status RawServerStreamingCall(const std::string& method, const std::string& request) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
    grpc::CompletionQueue cq;
    std::unique_ptr<grpc::GenericClientAsyncReaderWriter> call =
        generic_->PrepareCall(&context, "/locus.v1.TerrainMapService/" + method, &cq);
    void* tag = nullptr;
    bool ok = false;
    const auto step = [&](int expected) {
      EXPECT_TRUE(cq.Next(&tag, &ok));
      EXPECT_EQ(tag, reinterpret_cast<void*>(expected));
      return ok;
    };
    call->StartCall(reinterpret_cast<void*>(1));
    step(1);
    const grpc::ByteBuffer request_bytes = Bytes(request);
    call->Write(request_bytes, reinterpret_cast<void*>(2));
    step(2);
    call->WritesDone(reinterpret_cast<void*>(3));
    step(3);
    grpc::ByteBuffer response;
    call->Read(&response, reinterpret_cast<void*>(4));
    const bool got_message = step(4);
    EXPECT_FALSE(got_message) << method << " answered garbage with a message";
    grpc::Status status;
    call->Finish(&status, reinterpret_cast<void*>(5));
    step(5);
    cq.Shutdown();
    while (cq.Next(&tag, &ok)) {
    }
    return status;
  }

  v1::Stats GetStats() {
    auto stub = v1::TerrainMapService::NewStub(server_->InProcessChannel());
    grpc::ClientContext context;
    v1::Stats stats;
    EXPECT_TRUE(stub->GetStats(&context, v1::StatsRequest(), &stats).ok());
    return stats;
  }

  std::unique_ptr<LocusServer> server_;
  std::unique_ptr<grpc::GenericStub> generic_;
};

std::string PlaneFrameBytes(uint64_t frame_id) {
  PlaneFrameOptions options;
  options.frame_id = frame_id;
  options.acquired_ns = 1'000'000'000LL * static_cast<int64_t>(frame_id);
  options.body_position_m.x() = 0.1 * static_cast<double>(frame_id);
  return MakePlaneFrameProto(options).SerializeAsString();
}

TEST_F(UndecodableMessagesTest, AStreamEndsInvalidArgumentAtTheMessageThatDoesNotParse) {
  RawFrameStream stream(generic_.get(),
                        {PlaneFrameBytes(1), PlaneFrameBytes(2), kGarbage, PlaneFrameBytes(3)});
  const grpc::Status status = stream.Await();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << status.error_message();
  EXPECT_THAT(status.error_message(), HasSubstr("message 3"));
  EXPECT_THAT(status.error_message(), HasSubstr("locus.v1.Frame"));
  // The frames before it were stored and acked, in order.
  ASSERT_THAT(stream.acks(), SizeIs(2));
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(stream.acks()[i].frame_id(), static_cast<uint64_t>(i + 1));
    EXPECT_EQ(stream.acks()[i].status().code(), 0) << stream.acks()[i].status().message();
  }
  EXPECT_EQ(GetStats().frames_stored(), 2u);
}

TEST_F(UndecodableMessagesTest, AStreamOfGoodFramesStillFinishesOk) {
  RawFrameStream stream(generic_.get(), {PlaneFrameBytes(1), PlaneFrameBytes(2)});
  const grpc::Status status = stream.Await();
  EXPECT_TRUE(status.ok()) << status.error_message();
  EXPECT_THAT(stream.acks(), SizeIs(2));
  EXPECT_EQ(GetStats().frames_stored(), 2u);
}

TEST_F(UndecodableMessagesTest, UnaryMethodsAnswerInvalidArgumentNamingTheRequestType) {
  const std::vector<std::pair<std::string, std::string>> methods = {
      {"GetElevationMap", "locus.v1.MapRequest"},
      {"GetStats", "locus.v1.StatsRequest"},
      {"ReportFootContacts", "locus.v1.ReportFootContactsRequest"},
      {"GetCompensation", "locus.v1.CompensationRequest"},
      {"ConfigureCompensation", "locus.v1.ConfigureCompensationRequest"},
      {"GetCalibration", "locus.v1.CalibrationRequest"},
      {"SetCalibration", "locus.v1.SetCalibrationRequest"},
  };
  for (const auto& [method, request_type] : methods) {
    const grpc::Status status = RawUnaryCall(method, kGarbage);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT)
        << method << ": " << status.error_message();
    EXPECT_THAT(status.error_message(), HasSubstr(method)) << method;
    EXPECT_THAT(status.error_message(), HasSubstr(request_type)) << method;
  }
}

TEST_F(UndecodableMessagesTest, ServerStreamingMethodsAnswerInvalidArgumentNamingTheRequestType) {
  for (const auto& [method, request_type] : std::vector<std::pair<std::string, std::string>>{
           {"GetSubimages", "locus.v1.SubimageRequest"},
           {"WatchElevationMap", "locus.v1.MapRequest"}}) {
    const grpc::Status status = RawServerStreamingCall(method, kGarbage);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT)
        << method << ": " << status.error_message();
    EXPECT_THAT(status.error_message(), HasSubstr(request_type)) << method;
  }
}

TEST_F(UndecodableMessagesTest, AGoodRequestAsRawBytesIsStillServed) {
  const grpc::Status status = RawUnaryCall("GetStats", v1::StatsRequest().SerializeAsString());
  EXPECT_TRUE(status.ok()) << status.error_message();
}

}  // namespace
}  // namespace locus::server
