// locus_fuzz_seeds DIR: writes the seed corpora of the fuzz targets into
// DIR/frame, DIR/map, DIR/record and DIR/raw_scan (made when absent), one
// file a seed, from the project's own encoders, so a seed is always in the current wire
// and record formats. deploy/fuzz.sh runs it before each fuzz run.

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <utility>

#include "core/preprocessed_frame.h"
#include "google/protobuf/text_format.h"
#include "locus/v1/elevation_map.pb.h"
#include "locus/v1/frame.pb.h"
#include "proto/conversions.h"
#include "sensor_bridge/device/raw_scan.h"
#include "sensor_bridge/device/raw_scan_format.h"
#include "storage/frame_info.h"
#include "storage/internal/record_format.h"
#include "tests/proto/test_frames.h"
#include "tests/server/test_frames.h"

namespace {

namespace fs = std::filesystem;
namespace internal = locus::storage::internal;

bool Write(const fs::path& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) std::fprintf(stderr, "locus_fuzz_seeds: cannot write %s\n", path.c_str());
  return static_cast<bool>(out);
}

// Frames: the analytic plane seen from the test robot (every pixel either
// on the ground or no return) at three sizes, and a frame of random samples
// with every field set.
std::vector<std::pair<std::string, locus::core::RangeFrame>> SeedFrames() {
  std::vector<std::pair<std::string, locus::core::RangeFrame>> frames;
  for (const int side : {8, 16, 32}) {
    locus::server::testing::PlaneFrameOptions options;
    options.rows = side;
    options.cols = side;
    frames.emplace_back("plane_" + std::to_string(side),
                        locus::server::testing::MakePlaneFrame(options));
  }
  frames.emplace_back("random_12x20",
                      locus::testing::MakeTestFrame("seed-source", 7, 1'000'000'000, 12, 20, 3));
  return frames;
}

// Map requests over the fuzzer's scene (a walk heading +x from the world
// origin, seeing the ground 1-9 m ahead): every reference frame and policy,
// with and without a band, cap and source.
constexpr std::pair<const char*, const char*> kMapRequests[] = {
    {"world_foothold", R"pb(polygon { x_m: 3.0 y_m: -0.5 }
                            polygon { x_m: 4.0 y_m: -0.5 }
                            polygon { x_m: 4.0 y_m: 0.5 }
                            polygon { x_m: 3.0 y_m: 0.5 }
                            resolution_m: 0.025
                            reference_frame: REFERENCE_FRAME_WORLD)pb"},
    {"world_fused_band", R"pb(polygon { x_m: 2.0 y_m: -1.0 }
                              polygon { x_m: 5.0 y_m: -1.0 }
                              polygon { x_m: 5.0 y_m: 1.0 }
                              polygon { x_m: 2.0 y_m: 1.0 }
                              resolution_m: 0.05
                              reference_frame: REFERENCE_FRAME_WORLD
                              band { min_m: -1.0 max_m: 1.0 }
                              policy: MAP_POLICY_FUSED
                              max_images: 2
                              source_id: "sim")pb"},
    {"body_current", R"pb(polygon { x_m: 2.0 y_m: -1.0 }
                          polygon { x_m: 4.0 y_m: -1.0 }
                          polygon { x_m: 3.0 y_m: 1.0 }
                          resolution_m: 0.05
                          reference_frame: REFERENCE_FRAME_BODY_CURRENT)pb"},
    {"body_at", R"pb(polygon { x_m: 1.0 y_m: -0.5 }
                     polygon { x_m: 2.0 y_m: -0.5 }
                     polygon { x_m: 2.0 y_m: 0.5 }
                     polygon { x_m: 1.0 y_m: 0.5 }
                     resolution_m: 0.025
                     reference_frame: REFERENCE_FRAME_BODY_AT
                     pose_in_world {
                       translation_m { x: 2.0 y: 0.0 z: 2.0 }
                       rotation { w: 0.98 x: 0.0 y: 0.0 z: 0.2 }
                     })pb"},
    {"custom_tilted", R"pb(polygon { x_m: -1.0 y_m: -1.0 }
                           polygon { x_m: 1.0 y_m: -1.0 }
                           polygon { x_m: 1.0 y_m: 1.0 }
                           polygon { x_m: -1.0 y_m: 1.0 }
                           resolution_m: 0.1
                           reference_frame: REFERENCE_FRAME_CUSTOM
                           pose_in_world {
                             translation_m { x: 4.0 y: 0.0 z: 0.5 }
                             rotation { w: 0.99 x: 0.1 y: 0.05 z: 0.0 }
                           })pb"},
};

// Record inputs: the first byte is the record fuzzer's mode (see
// record_fuzzer.cc): 0 payload, 1 whole record, 2 payload + index/keys, 3
// whole record + raw index/keys.
bool WriteRecordSeeds(const fs::path& dir,
                      const std::vector<std::pair<std::string, locus::core::RangeFrame>>& frames) {
  bool ok = true;
  for (const auto& [name, frame] : frames) {
    absl::StatusOr<locus::core::PreprocessedFrame> preprocessed =
        locus::core::PreprocessFrame(frame);
    if (!preprocessed.ok()) {
      std::fprintf(stderr, "locus_fuzz_seeds: %s: %s\n", name.c_str(),
                   preprocessed.status().ToString().c_str());
      return false;
    }
    const std::string record = internal::EncodeFrameRecord(*preprocessed);
    const std::string payload = record.substr(internal::kRecordHeaderBytes);
    ok &= Write(dir / (name + "_payload"), std::string(1, '\0') + payload);
    ok &= Write(dir / (name + "_record"), std::string(1, '\1') + record);
    const std::string index =
        internal::EncodeIndexValue(locus::storage::InfoOf(*preprocessed), record.size());
    ok &= Write(dir / (name + "_index"), std::string(1, '\2') + index.substr(8));
    ok &= Write(dir / (name + "_index_raw"), std::string(1, '\3') + index);
    const locus::storage::FrameKey key{frame.source_id, frame.frame_id};
    ok &= Write(dir / (name + "_key"), std::string(1, '\3') + internal::RecordKey(key));
  }
  return ok;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: locus_fuzz_seeds DIR\n");
    return 2;
  }
  const fs::path root = argv[1];
  for (const char* target : {"frame", "map", "record", "raw_scan"}) {
    fs::create_directories(root / target);
  }

  const auto frames = SeedFrames();
  bool ok = true;
  for (const auto& [name, frame] : frames) {
    locus::v1::Frame wire;
    locus::proto::FrameToProto(frame, &wire);
    ok &= Write(root / "frame" / name, wire.SerializeAsString());
  }
  for (const auto& [name, text] : kMapRequests) {
    locus::v1::MapRequest request;
    if (!google::protobuf::TextFormat::ParseFromString(text, &request)) {
      std::fprintf(stderr, "locus_fuzz_seeds: map request %s does not parse\n", name);
      return 1;
    }
    ok &= Write(root / "map" / name, request.SerializeAsString());
  }
  ok &= WriteRecordSeeds(root / "record", frames);
  // Raw scanner frames as an acquisition unit sends them: six legs, and none.
  for (const auto& [name, frame] : frames) {
    locus::device::RawScan scan = locus::device::ScanFromFrame(frame);
    ok &= Write(root / "raw_scan" / name, locus::device::EncodeRawScan(scan));
    scan.legs.clear();
    ok &= Write(root / "raw_scan" / (name + "_no_legs"), locus::device::EncodeRawScan(scan));
  }
  return ok ? 0 : 1;
}
