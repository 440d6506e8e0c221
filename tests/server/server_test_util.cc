#include "tests/server/server_test_util.h"

#include <chrono>
#include <thread>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/notification.h"
#include "absl/time/clock.h"
#include "grpc/health/v1/health.pb.h"
#include "grpcpp/generic/generic_stub.h"
#include "locus_test/reflection.pb.h"
#include "tests/server/test_frames.h"

namespace locus::server::testing {
namespace {

using locus_test::reflection::ServerReflectionRequest;
using locus_test::reflection::ServerReflectionResponse;

std::chrono::system_clock::time_point Deadline() {
  return std::chrono::system_clock::now() + std::chrono::seconds(30);
}

absl::Status FromGrpc(const grpc::Status& status) {
  return absl::Status(static_cast<absl::StatusCode>(status.error_code()), status.error_message());
}

// One reflection request, then half-close; collects the responses.
class ReflectionCall final
    : public grpc::ClientBidiReactor<ServerReflectionRequest, ServerReflectionResponse> {
 public:
  ReflectionCall(
      grpc::TemplatedGenericStub<ServerReflectionRequest, ServerReflectionResponse>& stub,
      ServerReflectionRequest request)
      : request_(std::move(request)) {
    context_.set_deadline(Deadline());
    stub.PrepareBidiStreamingCall(&context_,
                                  "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo",
                                  grpc::StubOptions(), this);
    StartWrite(&request_);
    StartRead(&response_);
    StartCall();
  }

  void OnWriteDone(bool /*ok*/) override { StartWritesDone(); }
  void OnReadDone(bool ok) override {
    if (!ok) return;
    responses_.push_back(response_);
    StartRead(&response_);
  }
  void OnDone(const grpc::Status& status) override {
    status_ = status;
    done_.Notify();
  }

  // Blocks until the call is over.
  absl::StatusOr<std::vector<ServerReflectionResponse>> Await() {
    done_.WaitForNotification();
    if (!status_.ok()) return FromGrpc(status_);
    return responses_;
  }

 private:
  grpc::ClientContext context_;
  ServerReflectionRequest request_;
  ServerReflectionResponse response_;
  std::vector<ServerReflectionResponse> responses_;
  grpc::Status status_;
  absl::Notification done_;
};

}  // namespace

StreamResult StreamAll(v1::TerrainMapService::Stub& stub, const std::vector<v1::Frame>& frames) {
  StreamResult result;
  grpc::ClientContext context;
  context.set_deadline(Deadline());
  std::unique_ptr<grpc::ClientReaderWriter<v1::Frame, v1::FrameAck>> stream =
      stub.StreamFrames(&context);
  // Write and read concurrently: the server reads only a few frames ahead
  // of the acks it has written.
  std::thread writer([&] {
    for (const v1::Frame& frame : frames) {
      if (!stream->Write(frame)) break;
    }
    stream->WritesDone();
  });
  v1::FrameAck ack;
  while (stream->Read(&ack)) result.acks.push_back(ack);
  writer.join();
  result.status = stream->Finish();
  return result;
}

std::string HealthCheck(const std::shared_ptr<grpc::Channel>& channel, const std::string& service) {
  grpc::TemplatedGenericStub<grpc::health::v1::HealthCheckRequest,
                             grpc::health::v1::HealthCheckResponse>
      stub(channel);
  grpc::health::v1::HealthCheckRequest request;
  request.set_service(service);
  grpc::health::v1::HealthCheckResponse response;
  grpc::ClientContext context;
  context.set_deadline(Deadline());
  absl::Notification done;
  grpc::Status status;
  stub.UnaryCall(&context, "/grpc.health.v1.Health/Check", grpc::StubOptions(), &request, &response,
                 [&](grpc::Status s) {
                   status = std::move(s);
                   done.Notify();
                 });
  done.WaitForNotification();
  if (!status.ok()) {
    return absl::StrCat("rpc error: ", status.error_code(), ": ", status.error_message());
  }
  return grpc::health::v1::HealthCheckResponse::ServingStatus_Name(response.status());
}

std::optional<absl::Duration> AwaitHealth(const std::shared_ptr<grpc::Channel>& channel,
                                          const std::string& want, absl::Duration timeout) {
  const absl::Time start = absl::Now();
  while (absl::Now() - start < timeout) {
    if (HealthCheck(channel) == want) return absl::Now() - start;
    absl::SleepFor(absl::Milliseconds(20));
  }
  return std::nullopt;
}

v1::FrameAck SendProbeFrame(const std::shared_ptr<grpc::Channel>& channel, uint64_t frame_id) {
  auto stub = v1::TerrainMapService::NewStub(channel);
  const StreamResult result =
      StreamAll(*stub, {MakePlaneFrameProto({.source_id = "probe", .frame_id = frame_id})});
  return result.acks.empty() ? v1::FrameAck() : result.acks.front();
}

absl::StatusOr<std::vector<std::string>> ReflectionListServices(
    const std::shared_ptr<grpc::Channel>& channel) {
  grpc::TemplatedGenericStub<ServerReflectionRequest, ServerReflectionResponse> stub(channel);
  ServerReflectionRequest request;
  request.set_list_services("");
  ReflectionCall call(stub, request);
  absl::StatusOr<std::vector<ServerReflectionResponse>> responses = call.Await();
  if (!responses.ok()) return responses.status();
  std::vector<std::string> names;
  for (const ServerReflectionResponse& response : *responses) {
    if (response.has_error_response()) {
      return absl::InternalError(
          absl::StrCat("reflection error: ", response.error_response().error_message()));
    }
    for (const auto& service : response.list_services_response().service()) {
      names.push_back(service.name());
    }
  }
  return names;
}

absl::StatusOr<std::vector<std::string>> ReflectionFilesContaining(
    const std::shared_ptr<grpc::Channel>& channel, const std::string& symbol) {
  grpc::TemplatedGenericStub<ServerReflectionRequest, ServerReflectionResponse> stub(channel);
  ServerReflectionRequest request;
  request.set_file_containing_symbol(symbol);
  ReflectionCall call(stub, request);
  absl::StatusOr<std::vector<ServerReflectionResponse>> responses = call.Await();
  if (!responses.ok()) return responses.status();
  std::vector<std::string> files;
  for (const ServerReflectionResponse& response : *responses) {
    if (response.has_error_response()) {
      return absl::NotFoundError(absl::StrCat("reflection error for ", symbol, ": ",
                                              response.error_response().error_message()));
    }
    for (const std::string& file : response.file_descriptor_response().file_descriptor_proto()) {
      files.push_back(file);
    }
  }
  return files;
}

void StreamPlaneWalk(v1::TerrainMapService::Stub& stub, int count) {
  std::vector<v1::Frame> frames;
  for (int i = 1; i <= count; ++i) {
    PlaneFrameOptions options;
    options.frame_id = i;
    options.acquired_ns = 1'000'000'000LL * i;
    options.body_position_m.x() = 0.1 * i;
    frames.push_back(MakePlaneFrameProto(options));
  }
  const StreamResult result = StreamAll(stub, frames);
  ASSERT_TRUE(result.status.ok()) << result.status.error_message();
  ASSERT_EQ(result.acks.size(), static_cast<size_t>(count));
  for (const v1::FrameAck& ack : result.acks) {
    ASSERT_EQ(ack.status().code(), 0) << ack.status().message();
  }
}

}  // namespace locus::server::testing
