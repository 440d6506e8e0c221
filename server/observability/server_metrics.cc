#include "server/observability/server_metrics.h"

#include <filesystem>
#include <system_error>

#include "absl/time/clock.h"
#include "program/version.h"
#include "server/observability/prometheus_text.h"

namespace locus::server::observability {
namespace {

void Gauge(PrometheusText* out, const char* name, const char* help, double value) {
  out->Family(name, "gauge", help);
  out->Sample(name, {}, value);
}

void Counter(PrometheusText* out, const char* name, const char* help, double value) {
  out->Family(name, "counter", help);
  out->Sample(name, {}, value);
}

void WritePools(const MetricsSources& sources, PrometheusText* out) {
  struct Column {
    const char* name;
    const char* type;
    const char* help;
    double (*value)(const WorkerPool&);
  };
  const Column columns[] = {
      {"locus_worker_threads", "gauge", "Threads of the worker pool.",
       [](const WorkerPool& p) { return double(p.threads()); }},
      {"locus_worker_busy", "gauge",
       "Tasks running in the pool now (pool=map: maps being computed).",
       [](const WorkerPool& p) { return double(p.running()); }},
      {"locus_worker_queue_depth", "gauge", "Tasks waiting for a thread of the pool.",
       [](const WorkerPool& p) { return double(p.queued()); }},
      {"locus_worker_queue_capacity", "gauge", "Most tasks that may wait; beyond, work is shed.",
       [](const WorkerPool& p) { return double(p.queue_capacity()); }},
      {"locus_worker_shed_total", "counter",
       "Tasks refused because the queue was full (maps: RESOURCE_EXHAUSTED; frames: refused).",
       [](const WorkerPool& p) { return double(p.refused()); }},
  };
  for (const Column& column : columns) {
    out->Family(column.name, column.type, column.help);
    for (const WorkerPool* pool : {sources.map_pool, sources.ingest_pool}) {
      if (pool != nullptr) out->Sample(column.name, {{"pool", pool->name()}}, column.value(*pool));
    }
  }
}

// The maps GetStats counts as shed, by why: refused for the work queued
// ahead (MapAdmission) or because the map queue was full.
void WriteMapsShed(const MetricsSources& sources, PrometheusText* out) {
  if (sources.map_pool == nullptr && sources.map_admission == nullptr) return;
  constexpr char kName[] = "locus_maps_shed_total";
  out->Family(kName, "counter",
              "Map requests refused RESOURCE_EXHAUSTED, by reason: admission (the work queued "
              "ahead, --max_map_queue_ms) or queue_full (--map_queue).");
  if (sources.map_admission != nullptr) {
    out->Sample(kName, {{"reason", "admission"}}, double(sources.map_admission->refused()));
  }
  if (sources.map_pool != nullptr) {
    out->Sample(kName, {{"reason", "queue_full"}}, double(sources.map_pool->refused()));
  }
}

void WriteImageQueue(const ImageQueue& queue, PrometheusText* out) {
  const ServiceCounters counters = queue.stats().counters();
  Counter(out, "locus_images_acquired_total",
          "Frames received on StreamFrames: stored, refused or duplicate (Table 1).",
          double(counters.images_acquired));
  Counter(out, "locus_frames_stored_total", "Frames newly stored (ingested) by this process.",
          double(counters.frames_stored));
  Counter(out, "locus_frames_refused_total", "Frames refused: invalid or not storable.",
          double(counters.frames_refused));
  Counter(out, "locus_maps_built_total", "Elevation maps served (Table 1).",
          double(counters.maps_built));
  Counter(out, "locus_points_computed_total",
          "KNOWN and OCCLUDED cells over every map served (Table 1).",
          double(counters.points_computed));
  Counter(out, "locus_subimages_transferred_total",
          "Subimages handed out, to GetSubimages or to maps (Table 1).",
          double(counters.subimages_transferred));
  Counter(out, "locus_subimaging_bytes_saved_total",
          "Image bytes subimaging did not transfer (Table 1).",
          double(counters.bytes_saved_by_subimaging));
  Gauge(out, "locus_frames_held", "Frames stored now (their metadata in RAM).",
        double(queue.size()));
  const FrameCacheUsage cache = queue.cache_usage();
  Gauge(out, "locus_frame_cache_bytes", "Decoded frames in the cache, bytes.", double(cache.bytes));
  Gauge(out, "locus_frame_cache_budget_bytes", "The cache's RAM budget (--cache_mb), bytes.",
        double(cache.budget_bytes));
  Gauge(out, "locus_frame_cache_frames", "Decoded frames in the cache.", double(cache.frames));
  Counter(out, "locus_frame_cache_hits_total", "Frame lookups served from the cache.",
          double(cache.hits));
  Counter(out, "locus_frame_cache_misses_total", "Frame lookups read from the store.",
          double(cache.misses));
  const uint64_t lookups = cache.hits + cache.misses;
  Gauge(out, "locus_frame_cache_hit_ratio", "Hits over lookups since the start (0 before any).",
        lookups == 0 ? 0.0 : double(cache.hits) / double(lookups));
}

}  // namespace

uint64_t DirectoryBytes(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code error;
  uint64_t bytes = 0;
  for (fs::recursive_directory_iterator it(dir, error), end; !error && it != end;
       it.increment(error)) {
    std::error_code size_error;
    if (it->is_regular_file(size_error)) {
      const uint64_t size = it->file_size(size_error);
      if (!size_error) bytes += size;
    }
  }
  return bytes;
}

std::string RenderServerMetrics(const MetricsSources& sources) {
  PrometheusText out;
  out.Family("locus_build_info", "gauge", "Always 1; the labels name the version and revision.");
  out.Sample("locus_build_info",
             {{"version", std::string(program::LocusVersion())},
              {"revision", std::string(program::GitRevision())}},
             1);
  Gauge(&out, "locus_uptime_seconds", "Seconds since the server started.",
        absl::ToDoubleSeconds(absl::Now() - sources.started));
  if (sources.rpcs != nullptr) sources.rpcs->Write(&out);
  WritePools(sources, &out);
  WriteMapsShed(sources, &out);
  if (sources.image_queue != nullptr) WriteImageQueue(*sources.image_queue, &out);
  if (!sources.store_dir.empty()) {
    Gauge(&out, "locus_store_disk_bytes", "Bytes of the store's files on disk (RocksDB).",
          double(DirectoryBytes(sources.store_dir)));
  }
  return out.text();
}

}  // namespace locus::server::observability
