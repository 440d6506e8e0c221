#include "storage/frame_store.h"

#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "core/ground_footprint.h"
#include "core/status_macros.h"
#include "storage/memory_frame_store.h"
#include "storage/rocksdb_frame_store.h"
#include "storage/store_spec.h"
#ifdef LOCUS_HAVE_POSTGRES
#include "storage/postgres_frame_store.h"
#endif

namespace locus::storage {

absl::StatusOr<StoredFrame> FrameStore::GetStored(const FrameKey& key) const {
  LOCUS_ASSIGN_OR_RETURN(core::PreprocessedFrame frame, Get(key));
  LOCUS_ASSIGN_OR_RETURN(std::vector<FrameInfo> infos, List());
  for (FrameInfo& info : infos) {
    if (info.key == key) return StoredFrame{std::move(frame), std::move(info)};
  }
  return absl::NotFoundError(absl::StrCat("frame ", key.source_id, "/", key.frame_id,
                                          " is not stored (reclaimed while read)"));
}

absl::StatusOr<std::vector<FrameInfo>> FrameStore::ListOver(
    const core::Polygon2& region_world) const {
  LOCUS_ASSIGN_OR_RETURN(std::vector<FrameInfo> infos, List());
  std::vector<FrameInfo> over;
  for (FrameInfo& info : infos) {
    const Eigen::Vector2d min = info.points_min_world_m.head<2>();
    const Eigen::Vector2d max = info.points_max_world_m.head<2>();
    if (min.x() > max.x() || min.y() > max.y()) continue;  // no valid point
    const core::GroundFootprint box =
        core::FootprintOfPoints({min, {max.x(), min.y()}, max, {min.x(), max.y()}});
    if (core::FootprintMeetsPolygon(box, region_world)) over.push_back(std::move(info));
  }
  return over;
}

absl::StatusOr<std::unique_ptr<FrameStore>> OpenFrameStore(std::string_view spec,
                                                           const FrameStoreOptions& options) {
  LOCUS_RETURN_IF_ERROR(ValidateRetentionPolicy(options.retention));
  LOCUS_ASSIGN_OR_RETURN(const StoreSpec parsed, ParseStoreSpec(spec));
  switch (parsed.kind) {
    case StoreSpec::Kind::kMemory:
      return NewMemoryFrameStore(options.retention, options.receive_clock);
    case StoreSpec::Kind::kRocksDb:
      return OpenRocksDbFrameStore(parsed.location, options.retention, options.receive_clock);
    case StoreSpec::Kind::kPostgres:
#ifdef LOCUS_HAVE_POSTGRES
      return OpenPostgresFrameStore(parsed.location, options.retention, options.receive_clock);
#else
      break;  // ParseStoreSpec refuses it in this build
#endif
  }
  return absl::InternalError("--store: unhandled kind");
}

}  // namespace locus::storage
