// Who may call what: the real server (in-process LocusServer on TCP
// loopback, plaintext) with a token file, and the real client library
// sending each token. Every method of locus.v1 and health, each token role.

#include <functional>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "client/terrain_map_client.h"
#include "gmock/gmock.h"
#include "google/protobuf/descriptor.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "locus/v1/terrain_map_service.grpc.pb.h"
#include "server/locus_server.h"
#include "tests/server/auth_test_support.h"
#include "tests/server/server_test_util.h"

namespace locus::server {
namespace {

using ::testing::HasSubstr;
using ::testing::UnorderedElementsAreArray;
using Stub = v1::TerrainMapService::Stub;

std::unique_ptr<grpc::ClientContext> Context() {
  auto context = std::make_unique<grpc::ClientContext>();
  context->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(20));
  return context;
}

template <typename Reader, typename Message>
grpc::Status Drain(Reader& reader, Message* message) {
  while (reader->Read(message)) {
  }
  return reader->Finish();
}

grpc::Status CallStreamFrames(Stub& stub) {
  auto context = Context();
  auto stream = stub.StreamFrames(context.get());
  stream->WritesDone();
  v1::FrameAck ack;
  return Drain(stream, &ack);
}
// A unary call of `method` with `request`.
template <typename Request, typename Response>
grpc::Status CallUnary(grpc::Status (Stub::*method)(grpc::ClientContext*, const Request&,
                                                    Response*),
                       Stub& stub, const Request& request = Request()) {
  auto context = Context();
  Response reply;
  return (stub.*method)(context.get(), request, &reply);
}
// A server-streaming call of `method` with a default (invalid) request, read to its end.
template <typename Request, typename Response>
grpc::Status CallServerStream(std::unique_ptr<grpc::ClientReader<Response>> (Stub::*method)(
                                  grpc::ClientContext*, const Request&),
                              Stub& stub) {
  auto context = Context();
  auto reader = (stub.*method)(context.get(), Request());
  Response response;
  return Drain(reader, &response);
}
grpc::Status CallGetStats(Stub& stub) { return CallUnary(&Stub::GetStats, stub); }
grpc::Status CallReportFootContacts(Stub& stub) {
  v1::ReportFootContactsRequest request;
  request.set_source_id("A");
  return CallUnary(&Stub::ReportFootContacts, stub, request);
}
grpc::Status CallGetCompensation(Stub& stub) {
  v1::CompensationRequest request;
  request.set_source_id("A");
  return CallUnary(&Stub::GetCompensation, stub, request);
}
grpc::Status CallConfigureCompensation(Stub& stub) {
  v1::ConfigureCompensationRequest request;
  request.set_source_id("A");
  return CallUnary(&Stub::ConfigureCompensation, stub, request);
}
grpc::Status CallGetCalibration(Stub& stub) {
  v1::CalibrationRequest request;
  request.set_source_id("A");
  return CallUnary(&Stub::GetCalibration, stub, request);
}

// The promise, written out independently of the server's table.
struct MethodCase {
  std::string name;
  std::set<std::string> roles;         // a token with any of these may call it
  grpc::StatusCode code_when_allowed;  // with the test's request
  std::function<grpc::Status(Stub&)> call;
};

const std::vector<MethodCase>& Methods() {
  using C = grpc::StatusCode;
  static const std::vector<MethodCase> methods = {
      {"StreamFrames", {"ingest"}, C::OK, CallStreamFrames},
      // No contacts: an invalid request, refused only once access is granted.
      {"ReportFootContacts", {"ingest"}, C::INVALID_ARGUMENT, CallReportFootContacts},
      // No polygon: an invalid request, refused only once access is granted.
      {"GetElevationMap",
       {"read"},
       C::INVALID_ARGUMENT,
       [](Stub& stub) { return CallUnary(&Stub::GetElevationMap, stub); }},
      {"WatchElevationMap",
       {"read"},
       C::INVALID_ARGUMENT,
       [](Stub& stub) { return CallServerStream(&Stub::WatchElevationMap, stub); }},
      {"GetSubimages",
       {"read"},
       C::INVALID_ARGUMENT,
       [](Stub& stub) { return CallServerStream(&Stub::GetSubimages, stub); }},
      {"GetStats", {"read"}, C::OK, CallGetStats},
      {"GetCompensation", {"read"}, C::OK, CallGetCompensation},
      // None was set for A.
      {"GetCalibration", {"read"}, C::NOT_FOUND, CallGetCalibration},
      {"ConfigureCompensation", {"admin"}, C::OK, CallConfigureCompensation},
      // No source_id: an invalid request.
      {"SetCalibration",
       {"admin"},
       C::INVALID_ARGUMENT,
       [](Stub& stub) { return CallUnary(&Stub::SetCalibration, stub); }},
  };
  return methods;
}

class AuthRoles : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string dir = testing::MakeAuthTestDir();
    token_file_ = dir + "/tokens";
    testing::WriteTokenFile(token_file_, {
                                             {"bridge", ingest_, "roles=ingest sources=A"},
                                             {"viewer", read_, "roles=read"},
                                             {"operator", admin_, "roles=admin"},
                                         });
    server_ = testing::StartServerWithTokens(token_file_);
  }

  std::unique_ptr<client::TerrainMapClient> ClientWith(const std::string& token) {
    return testing::ClientWithToken(server_->address(), token);
  }

  std::string token_file_;
  const std::string ingest_ = testing::NewToken();
  const std::string read_ = testing::NewToken();
  const std::string admin_ = testing::NewToken();
  std::unique_ptr<LocusServer> server_;
};

TEST_F(AuthRoles, TheTableNamesEveryMethodOfTheService) {
  const google::protobuf::ServiceDescriptor* service =
      google::protobuf::DescriptorPool::generated_pool()->FindServiceByName(
          "locus.v1.TerrainMapService");
  ASSERT_NE(service, nullptr);
  std::vector<std::string> in_proto;
  for (int i = 0; i < service->method_count(); ++i) in_proto.push_back(service->method(i)->name());
  std::vector<std::string> in_table;
  for (const MethodCase& method : Methods()) in_table.push_back(method.name);
  EXPECT_THAT(in_table, UnorderedElementsAreArray(in_proto));
}

TEST_F(AuthRoles, EachRoleMayCallExactlyItsMethods) {
  const std::pair<std::string, std::string> roles[] = {
      {"ingest", ingest_}, {"read", read_}, {"admin", admin_}};
  for (const auto& [role, token] : roles) {
    auto client = ClientWith(token);
    for (const MethodCase& method : Methods()) {
      const grpc::Status status = method.call(client->stub());
      if (method.roles.count(role) > 0) {
        EXPECT_EQ(status.error_code(), method.code_when_allowed)
            << role << " calling " << method.name << ": " << status.error_message();
      } else {
        EXPECT_EQ(status.error_code(), grpc::StatusCode::PERMISSION_DENIED)
            << role << " calling " << method.name << ": " << status.error_message();
        EXPECT_THAT(status.error_message(),
                    HasSubstr(method.name + ": needs role " + *method.roles.begin()));
      }
    }
  }
}

TEST_F(AuthRoles, AMissingOrUnknownTokenIsUnauthenticatedOnEveryMethod) {
  auto anonymous = ClientWith("");
  auto stranger = ClientWith(testing::NewToken());
  for (const MethodCase& method : Methods()) {
    const grpc::Status without = method.call(anonymous->stub());
    EXPECT_EQ(without.error_code(), grpc::StatusCode::UNAUTHENTICATED) << method.name;
    EXPECT_THAT(without.error_message(), HasSubstr("no bearer token")) << method.name;
    const grpc::Status unknown = method.call(stranger->stub());
    EXPECT_EQ(unknown.error_code(), grpc::StatusCode::UNAUTHENTICATED) << method.name;
    EXPECT_THAT(unknown.error_message(), HasSubstr("not one this server accepts")) << method.name;
  }
}

TEST_F(AuthRoles, ANonBearerAuthorizationIsUnauthenticated) {
  auto channel = grpc::CreateChannel(server_->address(), grpc::InsecureChannelCredentials());
  auto stub = v1::TerrainMapService::NewStub(channel);
  grpc::ClientContext context;
  context.AddMetadata("authorization", "Basic " + read_);
  v1::Stats reply;
  const grpc::Status status = stub->GetStats(&context, v1::StatsRequest(), &reply);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_THAT(status.error_message(), HasSubstr("not one 'Bearer TOKEN'"));
}

TEST_F(AuthRoles, HealthAndReflectionAreOpenToAll) {
  auto anonymous = ClientWith("");
  EXPECT_EQ(testing::HealthCheck(anonymous->channel()), "SERVING");
  EXPECT_EQ(testing::HealthCheck(anonymous->channel(), "locus.v1.TerrainMapService"), "SERVING");
  auto stranger = ClientWith(testing::NewToken());
  EXPECT_EQ(testing::HealthCheck(stranger->channel()), "SERVING");
  absl::StatusOr<std::vector<std::string>> services =
      testing::ReflectionListServices(anonymous->channel());
  ASSERT_TRUE(services.ok()) << services.status();
  EXPECT_THAT(*services, ::testing::Contains("locus.v1.TerrainMapService"));
}

TEST_F(AuthRoles, InProcessCallsAreCheckedToo) {
  auto stub = v1::TerrainMapService::NewStub(server_->InProcessChannel());
  EXPECT_EQ(CallGetStats(*stub).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  grpc::ClientContext context;
  context.AddMetadata("authorization", "Bearer " + read_);
  v1::Stats reply;
  EXPECT_TRUE(stub->GetStats(&context, v1::StatsRequest(), &reply).ok());
}

TEST(AuthWithoutTokenFile, EveryCallerMayCallEveryMethod) {
  ServerOptions options;
  options.listen_address = "127.0.0.1:0";
  options.store_spec = "memory";
  auto server = LocusServer::Start(options).value();
  auto client = client::TerrainMapClient::Connect(server->address()).value();
  for (const MethodCase& method : Methods()) {
    EXPECT_EQ(method.call(client->stub()).error_code(), method.code_when_allowed) << method.name;
  }
}

}  // namespace
}  // namespace locus::server
