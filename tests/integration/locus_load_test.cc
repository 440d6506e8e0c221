// locus-load against the real locus-server (RocksDB store in a temp dir) fed
// by the real locus-bridge on the simulator: the runs are bounded as asked,
// count every request, and report in text and JSON.

#include <csignal>
#include <optional>
#include <regex>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/time.h"
#include "gtest/gtest.h"
#include "tests/integration/child_process.h"
#include "tests/support/status_matchers.h"

namespace locus {
namespace {

using ::locus::testing::ChildProcess;
using ::locus::testing::IsOk;
using ::locus::testing::ReadFile;
using ::locus::testing::RunProgram;

// A number of the report's JSON, by key ("count", "p50", ...); NaN when absent.
double JsonNumber(const std::string& json, const std::string& key) {
  std::smatch match;
  if (!std::regex_search(json, match, std::regex(absl::StrCat("\"", key, "\": ([-0-9.eE+]+)")))) {
    return std::nan("");
  }
  return std::stod(match[1]);
}

class LocusLoad : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(testing::MakeTempDir());
    const std::string port_file = *dir_ + "/port";
    auto server = ChildProcess::Start(LOCUS_SERVER_PATH,
                                      {"--listen", "127.0.0.1:0", "--store",
                                       "rocksdb:" + *dir_ + "/store", "--port_file", port_file},
                                      *dir_ + "/server.log");
    ASSERT_THAT(server, IsOk());
    server_ = new std::optional<ChildProcess>(*std::move(server));
    auto port = testing::WaitForPortFile(port_file, absl::Seconds(30));
    ASSERT_THAT(port, IsOk());
    address_ = new std::string(absl::StrCat("127.0.0.1:", *port));
    auto bridge =
        RunProgram(LOCUS_BRIDGE_PATH,
                   {"--server", *address_, "--source", "sim", "--scenario", "obstacle-course",
                    "--steps", "6", "--noise-m", "0.02", "--seed", "3"},
                   *dir_ + "/bridge.log", absl::Seconds(120));
    ASSERT_THAT(bridge, IsOk());
    ASSERT_EQ(*bridge, 0) << ReadFile(*dir_ + "/bridge.log");
  }

  static void TearDownTestSuite() {
    if (server_ != nullptr && server_->has_value()) (*server_)->Signal(SIGTERM);
    delete server_;
    delete address_;
    delete dir_;
  }

  // Runs locus-load with `args` after --server: exit code, report in `json`.
  int Load(std::vector<std::string> args, std::string* json, const std::string& name) {
    const std::string json_path = absl::StrCat(*dir_, "/", name, ".json");
    args.insert(args.begin(), {"--server", *address_, "--json", json_path});
    auto code = RunProgram(LOCUS_LOAD_PATH, args, absl::StrCat(*dir_, "/", name, ".log"),
                           absl::Seconds(120));
    EXPECT_THAT(code, IsOk());
    *json = ReadFile(json_path);
    log_ = ReadFile(absl::StrCat(*dir_, "/", name, ".log"));
    return code.ok() ? *code : -1;
  }

  static std::string* dir_;
  static std::string* address_;
  static std::optional<ChildProcess>* server_;
  std::string log_;
};

std::string* LocusLoad::dir_ = nullptr;
std::string* LocusLoad::address_ = nullptr;
std::optional<ChildProcess>* LocusLoad::server_ = nullptr;

TEST_F(LocusLoad, ClosedLoopFootholdRunSendsExactlyTheRequestsAskedAndAllSucceed) {
  std::string json;
  ASSERT_EQ(Load({"--concurrency", "8", "--requests", "300", "--warmup_s", "0.2", "--mix",
                  "foothold", "--seed", "5"},
                 &json, "closed"),
            0)
      << log_;
  EXPECT_EQ(JsonNumber(json, "count"), 300) << json;
  EXPECT_EQ(JsonNumber(json, "errors"), 0) << json;
  EXPECT_EQ(JsonNumber(json, "OK"), 300) << json;
  const double min = JsonNumber(json, "min"), p50 = JsonNumber(json, "p50"),
               p99 = JsonNumber(json, "p99"), max = JsonNumber(json, "max");
  EXPECT_GT(min, 0.0);
  EXPECT_LE(min, p50);
  EXPECT_LE(p50, p99);
  EXPECT_LE(p99, max);
  EXPECT_GT(JsonNumber(json, "qps"), 0.0);
  // The text report ghz users read.
  for (const char* line : {"Requests/sec:", "p99.9", "Latency histogram", "[OK] 300"}) {
    EXPECT_NE(log_.find(line), std::string::npos) << line << "\n" << log_;
  }
}

TEST_F(LocusLoad, OpenLoopRunSendsOneRequestPerDueTimeOfItsDuration) {
  std::string json;
  ASSERT_EQ(Load({"--concurrency", "4", "--duration_s", "1", "--rate", "50", "--mix", "body",
                  "--interval_s", "0.5"},
                 &json, "open"),
            0)
      << log_;
  // By due time: 25 in each half second.
  EXPECT_NE(json.find("\"intervals\": [{\"start_s\": 0, \"count\": 25, \"errors\": 0"),
            std::string::npos)
      << json;
  EXPECT_NE(json.find("{\"start_s\": 0.5, \"count\": 25, \"errors\": 0"), std::string::npos)
      << json;
  EXPECT_NE(log_.find("Latency by interval"), std::string::npos) << log_;
  // Due times start + i / 50 s within the 1 s measured: exactly 50 requests.
  EXPECT_EQ(JsonNumber(json, "count"), 50) << json;
  EXPECT_EQ(JsonNumber(json, "errors"), 0) << json;
  EXPECT_EQ(JsonNumber(json, "rate_per_s"), 50) << json;
  EXPECT_GE(JsonNumber(json, "total_s"), 0.98 - 1.0 / 50) << json;
}

TEST_F(LocusLoad, BadUsageExitsTwoNamingTheFlag) {
  std::string json;
  EXPECT_EQ(Load({"--concurrency", "0", "--requests", "10"}, &json, "usage"), 2);
  EXPECT_NE(log_.find("--concurrency"), std::string::npos) << log_;
  EXPECT_EQ(Load({"--requests", "10", "--duration_s", "1"}, &json, "both"), 2);
  EXPECT_NE(log_.find("--requests"), std::string::npos) << log_;
  EXPECT_EQ(Load({"--requests", "10", "--mix", "everything"}, &json, "mix"), 2);
  EXPECT_NE(log_.find("--mix"), std::string::npos) << log_;
}

TEST_F(LocusLoad, FootholdRunOverAGivenRegionFarFromTheWalkCompletesEveryRequest) {
  std::string json;
  // A region given far from the walk: every request still completes, each map
  // all UNKNOWN (a valid answer), so the run counts them as OK.
  ASSERT_EQ(Load({"--requests", "20", "--region", "500,500;510,500;510,510;500,510"}, &json, "far"),
            0)
      << log_;
  EXPECT_EQ(JsonNumber(json, "count"), 20) << json;
}

}  // namespace
}  // namespace locus
