// Server reflection describes every service locus-server runs, health
// included, well enough for a generic client to call them; health says
// NOT_SERVING while a shutdown (SIGTERM) drains the accepted work.

#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/synchronization/notification.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "gmock/gmock.h"
#include "google/protobuf/descriptor.h"
#include "google/protobuf/descriptor.pb.h"
#include "google/protobuf/descriptor_database.h"
#include "google/protobuf/dynamic_message.h"
#include "grpcpp/generic/generic_stub.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "locus/v1/terrain_map_service.grpc.pb.h"
#include "server/locus_server.h"
#include "tests/server/server_test_util.h"

namespace locus::server {
namespace {

using ::testing::IsSupersetOf;

std::unique_ptr<LocusServer> StartOnLoopback() {
  ServerOptions options;
  options.listen_address = "127.0.0.1:0";
  options.store_spec = "memory";
  options.map_workers = 2;  // fewer than the map queue holds, on any machine
  absl::StatusOr<std::unique_ptr<LocusServer>> server = LocusServer::Start(options);
  EXPECT_TRUE(server.ok()) << server.status();
  return server.ok() ? *std::move(server) : nullptr;
}

// A unary call of `method` with `request`'s bytes through a generic stub:
// the status, the reply's bytes in *reply.
grpc::Status CallGenerically(const std::shared_ptr<grpc::Channel>& channel,
                             const std::string& method, const std::string& request,
                             std::string* reply) {
  grpc::GenericStub stub(channel);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(20));
  grpc::Slice slice(request);
  grpc::ByteBuffer request_bytes(&slice, 1);
  grpc::ByteBuffer reply_bytes;
  grpc::Status status;
  absl::Notification done;
  stub.UnaryCall(&context, method, grpc::StubOptions(), &request_bytes, &reply_bytes,
                 [&](grpc::Status s) {
                   status = std::move(s);
                   done.Notify();
                 });
  done.WaitForNotification();
  std::vector<grpc::Slice> slices;
  reply->clear();
  if (status.ok() && reply_bytes.Dump(&slices).ok()) {
    for (const grpc::Slice& s : slices)
      reply->append(reinterpret_cast<const char*>(s.begin()), s.size());
  }
  return status;
}

TEST(Reflection, EveryServiceResolvesAndAGenericClientCallsItsUnaryMethods) {
  std::unique_ptr<LocusServer> server = StartOnLoopback();
  ASSERT_NE(server, nullptr);
  auto channel = grpc::CreateChannel(server->address(), grpc::InsecureChannelCredentials());
  absl::StatusOr<std::vector<std::string>> services = testing::ReflectionListServices(channel);
  ASSERT_TRUE(services.ok()) << services.status();
  EXPECT_THAT(*services, IsSupersetOf({"locus.v1.TerrainMapService", "grpc.health.v1.Health",
                                       "grpc.reflection.v1alpha.ServerReflection"}));

  // Only what reflection sends: a pool built from its file descriptors.
  google::protobuf::SimpleDescriptorDatabase database;
  for (const std::string& service : *services) {
    absl::StatusOr<std::vector<std::string>> files =
        testing::ReflectionFilesContaining(channel, service);
    ASSERT_TRUE(files.ok()) << files.status();
    ASSERT_FALSE(files->empty()) << service;
    for (const std::string& bytes : *files) {
      google::protobuf::FileDescriptorProto file;
      ASSERT_TRUE(file.ParseFromString(bytes)) << service;
      database.Add(file);  // false for a file already added: imports repeat
    }
  }
  google::protobuf::DescriptorPool pool(&database);
  // What gRPC answers for a method nobody serves, to tell it from a served
  // method that is not implemented yet (UNIMPLEMENTED naming what it waits
  // for).
  std::string unused;
  const grpc::Status unknown =
      CallGenerically(channel, "/locus.v1.TerrainMapService/NoSuchMethod", "", &unused);
  ASSERT_EQ(unknown.error_code(), grpc::StatusCode::UNIMPLEMENTED);
  google::protobuf::DynamicMessageFactory factory(&pool);
  int unary_calls = 0;
  for (const std::string& name : *services) {
    const google::protobuf::ServiceDescriptor* service = pool.FindServiceByName(name);
    ASSERT_NE(service, nullptr) << name << " does not resolve";
    EXPECT_GT(service->method_count(), 0) << name;
    for (int i = 0; i < service->method_count(); ++i) {
      const google::protobuf::MethodDescriptor* method = service->method(i);
      ASSERT_NE(method->input_type(), nullptr) << method->full_name();
      ASSERT_NE(method->output_type(), nullptr) << method->full_name();
      if (method->client_streaming() || method->server_streaming()) continue;
      // A default request, made from the reflected type alone.
      std::unique_ptr<google::protobuf::Message> request(
          factory.GetPrototype(method->input_type())->New());
      std::string reply;
      const grpc::Status status =
          CallGenerically(channel, absl::StrCat("/", name, "/", method->name()),
                          request->SerializeAsString(), &reply);
      ++unary_calls;
      // Served (an empty request may well be refused), never unknown.
      EXPECT_FALSE(status.error_code() == unknown.error_code() &&
                   status.error_message() == unknown.error_message())
          << method->full_name() << ": " << status.error_message();
      if (status.ok()) {
        std::unique_ptr<google::protobuf::Message> parsed(
            factory.GetPrototype(method->output_type())->New());
        EXPECT_TRUE(parsed->ParseFromString(reply)) << method->full_name();
      }
    }
  }
  EXPECT_GE(unary_calls, 3);  // Health.Check and GetStats among them
}

TEST(HealthWhileDraining, SaysNotServingWhileAcceptedMapsFinishThenTheyAreAnswered) {
  std::unique_ptr<LocusServer> server = StartOnLoopback();
  ASSERT_NE(server, nullptr);
  auto channel = grpc::CreateChannel(server->address(), grpc::InsecureChannelCredentials());
  auto stub = v1::TerrainMapService::NewStub(channel);
  testing::StreamPlaneWalk(*stub, 1);
  ASSERT_EQ(testing::HealthCheck(channel), "SERVING");

  // Every map thread held, so that the map asked next waits in the queue:
  // accepted work the shutdown must let finish.
  absl::Notification release;
  const int threads = server->map_pool().threads();
  for (int i = 0; i < threads; ++i) {
    ASSERT_TRUE(server->map_pool().TrySubmit([&release] { release.WaitForNotification(); }));
  }
  while (server->map_pool().running() < threads) absl::SleepFor(absl::Milliseconds(5));
  grpc::ClientContext map_context;
  map_context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
  const v1::MapRequest request =
      testing::ParseText<v1::MapRequest>(testing::kFrontSquareMapRequest);
  v1::ElevationMap map;
  grpc::Status map_status;
  absl::Notification map_done;
  stub->async()->GetElevationMap(&map_context, &request, &map, [&](grpc::Status status) {
    map_status = std::move(status);
    map_done.Notify();
  });
  while (server->map_pool().queued() < 1) absl::SleepFor(absl::Milliseconds(5));

  // What SIGTERM does in locus-server (server/main.cc).
  std::thread shutdown([&server] { server->Shutdown(absl::Seconds(30)); });
  std::string health;
  const absl::Time give_up = absl::Now() + absl::Seconds(10);
  do {
    health = testing::HealthCheck(channel);
  } while (health == "SERVING" && absl::Now() < give_up);
  EXPECT_EQ(health, "NOT_SERVING");
  EXPECT_FALSE(map_done.HasBeenNotified());

  release.Notify();
  map_done.WaitForNotification();
  EXPECT_TRUE(map_status.ok()) << map_status.error_message();
  shutdown.join();
}

}  // namespace
}  // namespace locus::server
