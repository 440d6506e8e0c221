// What an operator sees of a real locus-server process: its log as JSON
// lines with a request id per call and no secret, and /metrics in the
// Prometheus text format, checked by promtool.

#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "gmock/gmock.h"
#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "locus/v1/terrain_map_service.grpc.pb.h"
#include "tests/integration/child_process.h"
#include "tests/integration/server_process.h"
#include "tests/server/auth_test_support.h"
#include "tests/server/server_test_util.h"
#include "tests/server/test_frames.h"
#include "tests/support/status_matchers.h"
// Last: it brings in <resolv.h>, whose `_res` macro breaks Eigen's headers.
#include "httplib.h"

namespace locus {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::ServerProcess;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr int kFrames = 3;

class Observability : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir();
    log_ = dir_ + "/server.log";
    ingest_token_ = server::testing::NewToken();
    read_token_ = server::testing::NewToken();
    server::testing::WriteTokenFile(dir_ + "/tokens",
                                    {{"robot", ingest_token_, "roles=ingest sources=test-scanner"},
                                     {"viewer", read_token_, "roles=read"}});
    auto server = ServerProcess::Start(
        LOCUS_SERVER_PATH, "rocksdb:" + dir_ + "/store", dir_, log_,
        {"--log_format=json", "--token_file=" + dir_ + "/tokens", "--metrics_listen=127.0.0.1:0",
         "--metrics_port_file=" + dir_ + "/metrics-port",
         // One map thread and a 1 ms bound on the queued work: a burst of
         // maps is shed by the admission (a lone call is always admitted).
         "--map_workers=1", "--max_map_queue_ms=1"});
    ASSERT_THAT(server, IsOk());
    server_.emplace(std::move(*server));
    auto metrics_port = testing::WaitForPortFile(dir_ + "/metrics-port", absl::Seconds(10));
    ASSERT_THAT(metrics_port, IsOk());
    metrics_port_ = *metrics_port;
    stub_ = v1::TerrainMapService::NewStub(
        grpc::CreateChannel(server_->address(), grpc::InsecureChannelCredentials()));
  }
  void TearDown() override {
    if (server_.has_value()) {
      EXPECT_THAT(server_->Stop(), IsOk());
    }
    testing::KeepForALookIfFailed(dir_, testing::ReadFile(log_), HasFailure());
  }

  std::unique_ptr<grpc::ClientContext> Context(const std::string& token,
                                               const std::string& request_id = "") {
    auto context = std::make_unique<grpc::ClientContext>();
    if (!token.empty()) context->AddMetadata("authorization", "Bearer " + token);
    if (!request_id.empty()) context->AddMetadata("x-request-id", request_id);
    return context;
  }

  // Frames 1..kFrames stored (ingest token), a map of the square they see,
  // Table 1 (read token), a map refused as INVALID_ARGUMENT and a call
  // without a token (UNAUTHENTICATED): the calls' request ids, as the
  // server sent them back.
  std::vector<std::string> MakeCalls() {
    std::vector<std::string> ids;
    // In the initial metadata, or with the status of a call that failed
    // before any reply.
    const auto sent_id = [&](const grpc::ClientContext& context) {
      for (const auto* metadata :
           {&context.GetServerInitialMetadata(), &context.GetServerTrailingMetadata()}) {
        const auto found = metadata->find("x-request-id");
        if (found != metadata->end()) {
          ids.emplace_back(found->second.data(), found->second.size());
          return;
        }
      }
      ADD_FAILURE() << "no x-request-id sent back";
    };
    {
      auto context = Context(ingest_token_);
      auto stream = stub_->StreamFrames(context.get());
      for (int i = 1; i <= kFrames; ++i) {
        EXPECT_TRUE(stream->Write(server::testing::MakePlaneFrameProto(
            {.frame_id = uint64_t(i), .acquired_ns = 1'000'000'000 * int64_t(i)})));
      }
      stream->WritesDone();
      v1::FrameAck ack;
      int acked = 0;
      while (stream->Read(&ack)) acked += ack.status().code() == 0;
      EXPECT_TRUE(stream->Finish().ok());
      EXPECT_EQ(acked, kFrames);
      sent_id(*context);
    }
    const auto map_request =
        server::testing::ParseText<v1::MapRequest>(server::testing::kFrontSquareMapRequest);
    {
      auto context = Context(read_token_, "client-chosen.id-1");
      v1::ElevationMap map;
      EXPECT_TRUE(stub_->GetElevationMap(context.get(), map_request, &map).ok());
      sent_id(*context);
      EXPECT_EQ(ids.back(), "client-chosen.id-1");
    }
    {
      auto context = Context(read_token_);
      v1::Stats stats;
      EXPECT_TRUE(stub_->GetStats(context.get(), v1::StatsRequest(), &stats).ok());
      sent_id(*context);
    }
    {
      auto context = Context(read_token_);
      v1::MapRequest bad = map_request;
      bad.set_resolution_m(-1);
      v1::ElevationMap map;
      EXPECT_EQ(stub_->GetElevationMap(context.get(), bad, &map).error_code(),
                grpc::StatusCode::INVALID_ARGUMENT);
      sent_id(*context);
    }
    {
      auto context = Context("");
      v1::Stats stats;
      EXPECT_EQ(stub_->GetStats(context.get(), v1::StatsRequest(), &stats).error_code(),
                grpc::StatusCode::UNAUTHENTICATED);
    }
    return ids;
  }

  // `count` maps of the front square at 1 cm (10,000 cells over the
  // frames: about 5 ms of work each) at once, each on its own thread; the
  // status codes.
  std::vector<grpc::StatusCode> MapBurst(int count) {
    v1::MapRequest request =
        server::testing::ParseText<v1::MapRequest>(server::testing::kFrontSquareMapRequest);
    request.set_resolution_m(0.01);
    std::vector<grpc::StatusCode> codes(count);
    std::vector<std::thread> threads;
    for (int i = 0; i < count; ++i) {
      threads.emplace_back([this, &request, &codes, i] {
        auto context = Context(read_token_);
        v1::ElevationMap map;
        codes[i] = stub_->GetElevationMap(context.get(), request, &map).error_code();
      });
    }
    for (std::thread& thread : threads) thread.join();
    return codes;
  }

  std::string Scrape() {
    httplib::Client http("127.0.0.1", metrics_port_);
    const httplib::Result response = http.Get("/metrics");
    if (!response) {
      ADD_FAILURE() << httplib::to_string(response.error());
      return "";
    }
    return response->body;
  }

  std::string dir_;
  std::string log_;
  std::string ingest_token_;
  std::string read_token_;
  std::optional<ServerProcess> server_;
  int metrics_port_ = 0;
  std::unique_ptr<v1::TerrainMapService::Stub> stub_;
};

std::string StringField(const google::protobuf::Struct& line, const std::string& key) {
  const auto it = line.fields().find(key);
  return it == line.fields().end() ? "" : it->second.string_value();
}

TEST_F(Observability, EveryLogLineIsJsonWithARequestIdPerCallAndNoToken) {
  const std::vector<std::string> ids = MakeCalls();
  ASSERT_THAT(server_->Stop(), IsOk());
  server_.reset();

  const std::string log = testing::ReadFile(log_);
  std::map<std::string, std::string> code_by_id;  // of the "rpc" lines
  int lines = 0;
  for (absl::string_view line : absl::StrSplit(log, '\n', absl::SkipEmpty())) {
    // The banner, on stdout for scripts, is the one line that is not the log.
    if (absl::StartsWith(line, "locus-server listening on ")) continue;
    ++lines;
    google::protobuf::Struct parsed;
    ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(std::string(line), &parsed).ok())
        << "not JSON: " << line;
    for (const char* key : {"time", "level", "program", "event"}) {
      EXPECT_FALSE(StringField(parsed, key).empty()) << key << " missing: " << line;
    }
    if (StringField(parsed, "event") == "rpc") {
      const std::string id = StringField(parsed, "request_id");
      EXPECT_FALSE(id.empty()) << line;
      EXPECT_FALSE(code_by_id.contains(id)) << "request id used twice: " << line;
      code_by_id[id] = StringField(parsed, "code");
      EXPECT_FALSE(StringField(parsed, "method").empty()) << line;
    }
  }
  EXPECT_GE(lines, 8);
  // Each call the client saw an id for is logged under it, with its code.
  ASSERT_EQ(ids.size(), 4u);
  EXPECT_EQ(code_by_id[ids[0]], "OK");  // StreamFrames
  EXPECT_EQ(code_by_id[ids[1]], "OK");  // the map, under the id the client chose
  EXPECT_EQ(code_by_id[ids[2]], "OK");  // GetStats
  EXPECT_EQ(code_by_id[ids[3]], "INVALID_ARGUMENT");
  EXPECT_EQ(code_by_id.size(), 5u);  // and the call refused UNAUTHENTICATED
  EXPECT_THAT(log, Not(HasSubstr(ingest_token_)));
  EXPECT_THAT(log, Not(HasSubstr(read_token_)));
  // No frame payload: the whole log is far smaller than one frame's pixels
  // (64 x 64 x 2 channels x 2 bytes).
  EXPECT_LT(log.size(), 16384u) << log;
}

TEST_F(Observability, MetricsAreValidPrometheusTextWithTheCallsAndCounters) {
  MakeCalls();
  httplib::Client http("127.0.0.1", metrics_port_);
  const httplib::Result response = http.Get("/metrics");
  ASSERT_TRUE(response) << httplib::to_string(response.error());
  EXPECT_EQ(response->status, 200);
  EXPECT_THAT(response->get_header_value("Content-Type"), HasSubstr("text/plain; version=0.0.4"));
  const std::string& text = response->body;
  for (
      const std::string& expected :
      {std::string(
           R"(locus_grpc_server_handled_total{grpc_service="locus.v1.TerrainMapService",grpc_method="GetElevationMap",grpc_code="OK"} 1)"),
       std::string(
           R"(locus_grpc_server_handled_total{grpc_service="locus.v1.TerrainMapService",grpc_method="GetElevationMap",grpc_code="INVALID_ARGUMENT"} 1)"),
       std::string(
           R"(locus_grpc_server_handled_total{grpc_service="locus.v1.TerrainMapService",grpc_method="GetStats",grpc_code="UNAUTHENTICATED"} 1)"),
       std::string(
           R"(locus_grpc_server_handling_seconds_count{grpc_service="locus.v1.TerrainMapService",grpc_method="StreamFrames",grpc_code="OK"} 1)"),
       std::string(
           R"(locus_grpc_server_handling_seconds_bucket{grpc_service="locus.v1.TerrainMapService",grpc_method="GetStats",grpc_code="OK",le="+Inf"} 1)"),
       absl::StrCat("locus_frames_stored_total ", kFrames),
       absl::StrCat("locus_images_acquired_total ", kFrames),
       std::string("locus_frames_refused_total 0"), std::string("locus_maps_built_total 1"),
       std::string(R"(locus_worker_queue_depth{pool="map"} 0)"),
       std::string(R"(locus_worker_shed_total{pool="ingest"} 0)"),
       std::string("locus_frame_cache_hit_ratio "), std::string("locus_store_disk_bytes "),
       std::string("locus_subimages_transferred_total "), std::string("locus_uptime_seconds "),
       std::string("locus_build_info{version=\"")}) {
    EXPECT_THAT(text, HasSubstr(expected + (absl::ascii_isdigit(expected.back()) ? "\n" : "")));
  }
  EXPECT_THAT(http.Get("/elsewhere")->status, 404);

  if (std::system("command -v promtool > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "promtool not found (Debian package prometheus, deploy/install_deps.sh): the "
                    "text is not checked by it";
  }
  const std::string scraped = dir_ + "/metrics.txt";
  std::ofstream(scraped) << text;
  const std::string check_log = dir_ + "/promtool.log";
  const int code = std::system(
      absl::StrCat("promtool check metrics < ", scraped, " > ", check_log, " 2>&1").c_str());
  EXPECT_EQ(code, 0) << testing::ReadFile(check_log);
}

TEST_F(Observability, MapsShedByTheAdmissionCountInMetricsAndStats) {
  MakeCalls();
  int shed = 0;
  int served = 0;
  // A burst normally sheds at once; a machine that serves a whole burst as
  // fast as it arrives gets a few more.
  for (int burst = 0; burst < 10 && shed == 0; ++burst) {
    for (const grpc::StatusCode code : MapBurst(16)) {
      if (code == grpc::StatusCode::OK) {
        ++served;
      } else {
        EXPECT_EQ(code, grpc::StatusCode::RESOURCE_EXHAUSTED);
        ++shed;
      }
    }
  }
  ASSERT_GT(shed, 0) << "no burst of 16 maps on one map thread was shed";
  EXPECT_GT(served, 0);

  const std::string text = Scrape();
  // The map queue (1,024 deep) refused none: every refusal is the admission's.
  EXPECT_THAT(text,
              HasSubstr(absl::StrCat(R"(locus_maps_shed_total{reason="admission"} )", shed, "\n")));
  EXPECT_THAT(text, HasSubstr("locus_maps_shed_total{reason=\"queue_full\"} 0\n"));
  EXPECT_THAT(
      text,
      HasSubstr(absl::StrCat(
          R"(locus_grpc_server_handled_total{grpc_service="locus.v1.TerrainMapService",grpc_method="GetElevationMap",grpc_code="RESOURCE_EXHAUSTED"} )",
          shed, "\n")));
  auto context = Context(read_token_);
  v1::Stats stats;
  ASSERT_TRUE(stub_->GetStats(context.get(), v1::StatsRequest(), &stats).ok());
  EXPECT_EQ(stats.maps_shed(), uint64_t(shed));
}

}  // namespace
}  // namespace locus
