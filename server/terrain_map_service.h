#ifndef LOCUS_SERVER_TERRAIN_MAP_SERVICE_H_
#define LOCUS_SERVER_TERRAIN_MAP_SERVICE_H_

#include <cstdint>

#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "core/locus_solver.h"
#include "grpcpp/grpcpp.h"
#include "locus/v1/terrain_map_service.grpc.pb.h"
#include "server/auth/call_authorizer.h"
#include "server/calibration_service.h"
#include "server/compensation_service.h"
#include "server/image_queue.h"
#include "server/internal/map_watch_reactor.h"
#include "server/internal/raw_messages.h"
#include "server/internal/task_timer.h"
#include "server/internal/work_tracker.h"
#include "server/map_admission.h"
#include "server/map_budget.h"
#include "server/server_options.h"
#include "server/worker_pool.h"

namespace locus::server {

struct TerrainMapServiceOptions {
  // A StreamFrames call reads its next frame only while fewer than this many
  // of its frames are unacknowledged (received, but the ack not yet written).
  int max_frames_in_flight_per_stream = 4;
  core::LocusSolverOptions solver;
  // What one map (GetElevationMap, or a watch's) may hold and examine.
  MapBudget map_budget;
  // WatchElevationMap: least time between the starts of two maps of one
  // watch, and the most watches open at once (beyond: RESOURCE_EXHAUSTED).
  absl::Duration watch_min_interval = absl::Milliseconds(200);
  int max_watches = 64;
  // Largest reply the server sends (its gRPC send limit): a map whose reply
  // would be larger is refused before any work.
  int64_t max_reply_bytes = ServerOptions{}.max_message_bytes;
  // GetElevationMap admits a map while the work queued ahead of it would
  // delay it at most this long (MapAdmission).
  absl::Duration max_map_queue_delay = absl::Milliseconds(ServerOptions{}.max_map_queue_ms);
  // Who may call what (its interceptor decides each call); null: everyone
  // may call everything.
  const auth::CallAuthorizer* authorizer = nullptr;
  // Each source's elevation-error controller: its corrections apply to
  // every map; null: no compensation (its methods answer FAILED_PRECONDITION).
  CompensationRegistry* compensation = nullptr;
  // Each source's scanner-to-body calibration; null: its methods answer
  // FAILED_PRECONDITION.
  CalibrationRegistry* calibration = nullptr;
};

// Every method of locus.v1.TerrainMapService over the callback API, taking
// and sending raw bytes: the service parses each request itself, so one
// that does not parse is INVALID_ARGUMENT naming the method and the message
// type (gRPC's own parsing answers UNIMPLEMENTED with no message, and ends
// a stream at such a message as if the client had half-closed it).
using RawTerrainMapService = v1::TerrainMapService::WithRawCallbackMethod_StreamFrames<
    v1::TerrainMapService::WithRawCallbackMethod_GetElevationMap<
        v1::TerrainMapService::WithRawCallbackMethod_GetSubimages<
            v1::TerrainMapService::WithRawCallbackMethod_WatchElevationMap<
                v1::TerrainMapService::WithRawCallbackMethod_ReportFootContacts<
                    v1::TerrainMapService::WithRawCallbackMethod_GetCompensation<
                        v1::TerrainMapService::WithRawCallbackMethod_ConfigureCompensation<
                            v1::TerrainMapService::WithRawCallbackMethod_GetCalibration<
                                v1::TerrainMapService::WithRawCallbackMethod_SetCalibration<
                                    v1::TerrainMapService::WithRawCallbackMethod_GetStats<
                                        v1::TerrainMapService::Service>>>>>>>>>>;

// locus.v1.TerrainMapService (gRFC L67 callback API). Handlers are thin:
// they parse, decode and validate on the gRPC thread, hand the work (frame
// storage, map computation) to worker pools, and answer from the worker.
// A full pool answers RESOURCE_EXHAUSTED rather than queueing without bound.
// Each method's request and response are the locus.v1 messages the proto
// names, as bytes; a request that does not parse is INVALID_ARGUMENT. With
// an authorizer every handler first refuses a call its token may not make
// (UNAUTHENTICATED or PERMISSION_DENIED, before the request is parsed).
//
// The pointed-to queue and pools must outlive the grpc::Server that runs
// this service, and the pools must keep running until Server::Shutdown has
// returned (queued work finishes the calls it belongs to).
class TerrainMapService final : public RawTerrainMapService {
 public:
  TerrainMapService(ImageQueue* image_queue, WorkerPool* ingest_pool, WorkerPool* map_pool,
                    const TerrainMapServiceOptions& options = {});

  // Shutdown, step 1: from now on new map requests and new frames are
  // refused with UNAVAILABLE; work already accepted goes on.
  void StartDraining();
  // Shutdown, step 2: blocks until every accepted map request is answered
  // and every accepted frame acknowledged, or `timeout` passes; true when
  // idle. Streams left open are then merely idle.
  bool AwaitIdle(absl::Duration timeout);
  bool draining() const { return work_.draining(); }
  internal::MapWatchCounters watch_counters() const { return watches_.counters(); }
  // Who refuses maps by the work queued ahead (GetStats' maps_shed and
  // /metrics count its refusals with the map pool's).
  const MapAdmission& map_admission() const { return map_admission_; }

  // Each frame gets one FrameAck, in the order the frames were sent: status
  // OK (duplicate = true when its key was already stored) once durably
  // stored; INVALID_ARGUMENT naming the field for a frame that does not
  // decode or validate; RESOURCE_EXHAUSTED when the ingest queue is full
  // (resend later); UNAVAILABLE while shutting down; the store's status when
  // it fails; PERMISSION_DENIED naming frame.source_id for a source the
  // call's token may not write (UNAUTHENTICATED once a token reload removed
  // the token). A refused frame is not stored and the stream goes on. The
  // call finishes OK once the client has half-closed and every ack is
  // written. A message that does not parse as a locus.v1.Frame ends the
  // stream: the frames before it are acked, then the call finishes
  // INVALID_ARGUMENT naming the message's place in the stream; it and any
  // after it are neither read nor acked.
  grpc::ServerBidiReactor<grpc::ByteBuffer, grpc::ByteBuffer>* StreamFrames(
      grpc::CallbackServerContext* context) override;

  // The map looks only at the frames that see its prism (polygon x band in
  // the map frame; the band derived from the frames over the polygon when
  // the request has none), newest first, max_images of them at most.
  // INVALID_ARGUMENT naming the field for a bad request, and naming the
  // limit for a grid beyond the solver's max_cells or a reply beyond
  // max_reply_bytes (checked before any work); FAILED_PRECONDITION for
  // BODY_CURRENT with no stored frame of the source; RESOURCE_EXHAUSTED,
  // with a google.rpc.RetryInfo and the grpc-retry-pushback-ms trailer
  // saying when to come back, when the work queued ahead would delay the
  // map beyond max_map_queue_delay (MapAdmission; refused before parsing
  // when the queue alone is past it) or the map queue is full; UNAVAILABLE
  // while shutting down;
  // DEADLINE_EXCEEDED or CANCELLED when the client stops waiting (the map
  // stops within a tile and frees its worker).
  grpc::ServerUnaryReactor* GetElevationMap(grpc::CallbackServerContext* context,
                                            const grpc::ByteBuffer* request,
                                            grpc::ByteBuffer* response) override;

  // The map of GetElevationMap at once when a frame of the source is stored
  // (otherwise when the first frame that can see the region is), then a new
  // one whenever a newly stored frame can see the region
  // (one the map would use: internal::MapWouldUseFrame), at most one per watch_min_interval; frames
  // stored while a map is built or written coalesce into the next map
  // (latest wins). BODY_CURRENT is resolved per map. Initial metadata is
  // sent at once. Ends with INVALID_ARGUMENT naming the field for a bad
  // request or the limit for a map too large (as GetElevationMap, at once); RESOURCE_EXHAUSTED
  // beyond max_watches; UNAVAILABLE while shutting down; CANCELLED when the client cancels. A full
  // map queue delays a map, it does not end the watch.
  grpc::ServerWriteReactor<grpc::ByteBuffer>* WatchElevationMap(
      grpc::CallbackServerContext* context, const grpc::ByteBuffer* request) override;

  // Counters since start-up (the paper's Table 1): subimages_transferred
  // counts subimages streamed by GetSubimages and those handed to maps
  // in-process; bytes_saved_by_subimaging the full-image bytes minus the
  // subimage bytes of each.
  grpc::ServerUnaryReactor* GetStats(grpc::CallbackServerContext* context,
                                     const grpc::ByteBuffer* request,
                                     grpc::ByteBuffer* response) override;

  // The Image Queue Manager's subimage query (ImageQueue::SelectSubimages, then LoadSubimages):
  // for each stored frame that sees the world-frame prism polygon_world x
  // band, newest first (at most max_images; of source_id when set), the
  // smallest rectangle of its image containing the prism's projection,
  // with its ranges, edges and geometry. INVALID_ARGUMENT naming the field
  // for a bad polygon_world or band (required); RESOURCE_EXHAUSTED when the
  // map queue is full; UNAVAILABLE while shutting down. No frame sees it:
  // OK with no message.
  grpc::ServerWriteReactor<grpc::ByteBuffer>* GetSubimages(
      grpc::CallbackServerContext* context, const grpc::ByteBuffer* request) override;
  // Closed-loop elevation compensation (server/compensation_service.h).
  // ReportFootContacts: the step's feet, their errors against the map
  // (built on a map worker) and the controller's new correction; refusals
  // as the proto says (INVALID_ARGUMENT naming the field, FAILED_PRECONDITION
  // naming step for a step not after the last, RESOURCE_EXHAUSTED when the
  // map queue is full, UNAVAILABLE while shutting down).
  grpc::ServerUnaryReactor* ReportFootContacts(grpc::CallbackServerContext* context,
                                               const grpc::ByteBuffer* request,
                                               grpc::ByteBuffer* response) override;
  // The source's controller and history.
  grpc::ServerUnaryReactor* GetCompensation(grpc::CallbackServerContext* context,
                                            const grpc::ByteBuffer* request,
                                            grpc::ByteBuffer* response) override;
  // Open or closed loop, gains, reset; the new state (no history).
  grpc::ServerUnaryReactor* ConfigureCompensation(grpc::CallbackServerContext* context,
                                                  const grpc::ByteBuffer* request,
                                                  grpc::ByteBuffer* response) override;
  // The source's calibration as SetCalibration stored it: NOT_FOUND when
  // none was; INVALID_ARGUMENT naming source_id.
  grpc::ServerUnaryReactor* GetCalibration(grpc::CallbackServerContext* context,
                                           const grpc::ByteBuffer* request,
                                           grpc::ByteBuffer* response) override;
  // Stores the source's calibration (admin; written on an ingest worker)
  // and answers it; INVALID_ARGUMENT naming the field (proto::CalibrationFromProto).
  grpc::ServerUnaryReactor* SetCalibration(grpc::CallbackServerContext* context,
                                           const grpc::ByteBuffer* request,
                                           grpc::ByteBuffer* response) override;

 private:
  // The authorizer's decision for the call (everything allowed without one).
  auth::CallAccess AccessOf(const grpc::CallbackServerContext* context) const;
  // `refusal` as it is, after putting its retry delay (if it records one) in
  // the call's grpc-retry-pushback-ms trailer, which gRPC's retry policy
  // honours. OK passes through.
  static absl::Status SheddingRefusal(grpc::CallbackServerContext* context, absl::Status refusal);
  // ReportFootContacts once its call is parsed and its source may report.
  grpc::ServerUnaryReactor* StartFootContactReport(
      internal::ParsedUnaryCall<v1::ReportFootContactsRequest, v1::ReportFootContactsResponse>*
          call);
  // The corrections in force for maps selected now (none without compensation).
  internal::ElevationCorrections CorrectionsInForce() const;

  // For GetStats's uptime.
  const absl::Time started_ = absl::Now();
  ImageQueue* const image_queue_;
  WorkerPool* const ingest_pool_;
  WorkerPool* const map_pool_;
  const TerrainMapServiceOptions options_;
  internal::WorkTracker work_;
  MapAdmission map_admission_;
  // For WatchElevationMap. Every watch is done before the service goes (the
  // grpc::Server's shutdown ends them).
  internal::TaskTimer watch_timer_;
  internal::MapWatchRegistry watches_;
};

}  // namespace locus::server

#endif  // LOCUS_SERVER_TERRAIN_MAP_SERVICE_H_
