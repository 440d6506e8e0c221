// ReportFootContacts: foot contacts for the elevation-error controller.
#include "absl/status/status.h"
#include "server/internal/call_replies.h"
#include "server/internal/raw_messages.h"
#include "server/terrain_map_service.h"

namespace locus::server {

grpc::ServerUnaryReactor* TerrainMapService::ReportFootContacts(
    grpc::CallbackServerContext* context, const grpc::ByteBuffer* request_bytes,
    grpc::ByteBuffer* response_bytes) {
  const auth::CallAccess access = AccessOf(context);
  auto* call =
      new internal::ParsedUnaryCall<v1::ReportFootContactsRequest, v1::ReportFootContactsResponse>(
          "ReportFootContacts", access.status(), *request_bytes, response_bytes);
  if (!call->parsed()) return call;
  // Contacts correct one source's maps: only a writer of that source may report them.
  if (absl::Status source = access.CheckSource("source_id", call->request().source_id());
      !source.ok()) {
    return internal::Reply(call, source);
  }
  return internal::Reply(call,
                         internal::NotYet("ReportFootContacts", "elevation-error controller"));
}

}  // namespace locus::server
