// A token writes only its own sources, and a token file reload takes
// effect: the real server in-process on TCP loopback, the real client.

#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "client/terrain_map_client.h"
#include "gmock/gmock.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "server/locus_server.h"
#include "tests/server/auth_test_support.h"
#include "tests/server/server_test_util.h"
#include "tests/server/test_frames.h"
#include "tests/support/status_matchers.h"

namespace locus::server {
namespace {

using ::locus::testing::StatusIs;
using ::testing::HasSubstr;

v1::Frame FrameOf(const std::string& source_id, uint64_t frame_id) {
  testing::PlaneFrameOptions options;
  options.source_id = source_id;
  options.frame_id = frame_id;
  options.acquired_ns = static_cast<int64_t>(frame_id) * 1'000'000'000;
  return testing::MakePlaneFrameProto(options);
}

class AuthIngestSources : public ::testing::Test {
 protected:
  void SetUp() override {
    token_file_ = testing::MakeAuthTestDir() + "/tokens";
    testing::WriteTokenFile(token_file_, {{"robot-a", robot_a_, "roles=ingest sources=A"},
                                          {"viewer", viewer_, "roles=read"}});
    server_ = testing::StartServerWithTokens(token_file_);
  }

  std::unique_ptr<client::TerrainMapClient> ClientWith(const std::string& token) {
    return testing::ClientWithToken(server_->address(), token);
  }

  std::string token_file_;
  const std::string robot_a_ = testing::NewToken();
  const std::string viewer_ = testing::NewToken();
  std::unique_ptr<LocusServer> server_;
};

TEST_F(AuthIngestSources, ATokenForSourceACannotWriteSourceB) {
  auto robot = ClientWith(robot_a_);
  const testing::StreamResult result =
      testing::StreamAll(robot->stub(), {FrameOf("A", 1), FrameOf("B", 1), FrameOf("A", 2)});
  ASSERT_TRUE(result.status.ok()) << result.status.error_message();
  ASSERT_EQ(result.acks.size(), 3u);
  EXPECT_EQ(result.acks[0].status().code(), 0) << result.acks[0].status().message();
  EXPECT_EQ(result.acks[1].status().code(), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_THAT(result.acks[1].status().message(),
              HasSubstr("frame.source_id: token 'robot-a' may not write source 'B'"));
  EXPECT_EQ(result.acks[2].status().code(), 0) << result.acks[2].status().message();

  // Nothing of B is stored; the viewer sees two frames, both of A.
  EXPECT_EQ(server_->image_queue().size(), 2u);
  absl::StatusOr<v1::Stats> stats = ClientWith(viewer_)->GetStats();
  ASSERT_TRUE(stats.ok()) << stats.status();
  EXPECT_EQ(stats->frames_stored(), 2u);
  EXPECT_EQ(stats->frames_refused(), 1u);
}

TEST_F(AuthIngestSources, FootContactsOfAnotherSourceAreRefused) {
  auto robot = ClientWith(robot_a_);
  grpc::ClientContext context;
  v1::ReportFootContactsRequest request;
  request.set_source_id("B");
  v1::ReportFootContactsResponse reply;
  const grpc::Status status = robot->stub().ReportFootContacts(&context, request, &reply);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_THAT(status.error_message(), HasSubstr("source_id: token 'robot-a' may not write"));
}

TEST_F(AuthIngestSources, AReloadTakesANewTokenAndDropsARemovedOne) {
  const std::string robot_b = testing::NewToken();
  testing::WriteTokenFile(token_file_, {{"robot-b", robot_b, "roles=ingest sources=B"},
                                        {"viewer", viewer_, "roles=read"}});
  absl::StatusOr<std::size_t> reloaded = server_->ReloadTokens();
  ASSERT_TRUE(reloaded.ok()) << reloaded.status();
  EXPECT_EQ(*reloaded, 2u);

  const testing::StreamResult by_b =
      testing::StreamAll(ClientWith(robot_b)->stub(), {FrameOf("B", 1)});
  ASSERT_TRUE(by_b.status.ok()) << by_b.status.error_message();
  ASSERT_EQ(by_b.acks.size(), 1u);
  EXPECT_EQ(by_b.acks[0].status().code(), 0) << by_b.acks[0].status().message();

  const testing::StreamResult by_a =
      testing::StreamAll(ClientWith(robot_a_)->stub(), {FrameOf("A", 1)});
  EXPECT_EQ(by_a.status.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_TRUE(by_a.acks.empty());
  EXPECT_EQ(server_->image_queue().size(), 1u);
}

TEST_F(AuthIngestSources, AStreamOpenAcrossAReloadThatRemovesItsTokenStopsStoring) {
  auto robot = ClientWith(robot_a_);
  grpc::ClientContext context;
  auto stream = robot->stub().StreamFrames(&context);
  v1::FrameAck ack;
  ASSERT_TRUE(stream->Write(FrameOf("A", 1)));
  ASSERT_TRUE(stream->Read(&ack));
  EXPECT_EQ(ack.status().code(), 0) << ack.status().message();

  testing::WriteTokenFile(token_file_, {{"viewer", viewer_, "roles=read"}});
  ASSERT_TRUE(server_->ReloadTokens().ok());
  ASSERT_TRUE(stream->Write(FrameOf("A", 2)));
  ASSERT_TRUE(stream->Read(&ack));
  EXPECT_EQ(ack.status().code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_THAT(ack.status().message(), HasSubstr("no longer one this server accepts"));
  stream->WritesDone();
  EXPECT_TRUE(stream->Finish().ok());
  EXPECT_EQ(server_->image_queue().size(), 1u);
}

TEST_F(AuthIngestSources, ABadFileOnReloadKeepsTheTokensBefore) {
  {
    std::ofstream out(token_file_, std::ios::trunc);
    out << "LOCUS-TOKENS 1\nrobot-a not-a-hash roles=ingest sources=A\n";
  }
  EXPECT_THAT(server_->ReloadTokens(),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr(token_file_ + ":2:")));
  const testing::StreamResult by_a =
      testing::StreamAll(ClientWith(robot_a_)->stub(), {FrameOf("A", 1)});
  ASSERT_TRUE(by_a.status.ok()) << by_a.status.error_message();
  ASSERT_EQ(by_a.acks.size(), 1u);
  EXPECT_EQ(by_a.acks[0].status().code(), 0);
}

TEST(AuthReloadWithoutTokenFile, IsAFailedPrecondition) {
  ServerOptions options;
  options.listen_address = "";
  options.store_spec = "memory";
  auto server = LocusServer::Start(options).value();
  EXPECT_THAT(server->ReloadTokens(), StatusIs(absl::StatusCode::kFailedPrecondition));
}

}  // namespace
}  // namespace locus::server
