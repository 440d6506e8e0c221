// Built outside the Locus tree against an installed Locus: checks a polygon
// with the core, then asks for the stats of a server at argv[1] (nothing
// listens there) and expects the client library's UNAVAILABLE, so headers,
// libraries, generated stubs and their dependencies all came from the
// installed package.
#include <iostream>
#include <memory>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "client/terrain_map_client.h"
#include "core/polygon.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: locus_consumer ADDRESS\n";
    return 2;
  }
  const locus::core::Polygon2 square{{{0, 0}, {1, 0}, {1, 1}, {0, 1}}};
  if (absl::Status valid = locus::core::ValidatePolygon(square, "square"); !valid.ok()) {
    std::cerr << valid << "\n";
    return 1;
  }
  absl::StatusOr<std::unique_ptr<locus::client::TerrainMapClient>> client =
      locus::client::TerrainMapClient::Connect(argv[1]);
  if (!client.ok()) {
    std::cerr << "Connect: " << client.status() << "\n";
    return 1;
  }
  absl::StatusOr<locus::v1::Stats> stats = (*client)->GetStats(absl::Seconds(2));
  std::cout << "GetStats(" << argv[1] << "): " << stats.status() << "\n";
  return absl::IsUnavailable(stats.status()) || absl::IsDeadlineExceeded(stats.status()) ? 0 : 1;
}
