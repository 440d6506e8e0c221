#ifndef LOCUS_SERVER_INTERNAL_CALL_REPLIES_H_
#define LOCUS_SERVER_INTERNAL_CALL_REPLIES_H_

#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "grpcpp/grpcpp.h"
#include "server/internal/raw_messages.h"

// What the handlers of TerrainMapService (server/handlers/, one file per
// RPC) share to answer a call at once.
namespace locus::server::internal {

// A bidirectional call answered with a status, reading nothing.
class StatusOnlyBidiReactor final
    : public grpc::ServerBidiReactor<grpc::ByteBuffer, grpc::ByteBuffer> {
 public:
  explicit StatusOnlyBidiReactor(grpc::Status status) { Finish(std::move(status)); }
  void OnDone() override { delete this; }
};

// A server-streaming call answered with a status and no messages.
template <typename Response>
class StatusOnlyWriteReactor final : public grpc::ServerWriteReactor<Response> {
 public:
  explicit StatusOnlyWriteReactor(grpc::Status status) { this->Finish(std::move(status)); }
  void OnDone() override { delete this; }
};

// Answers `call` with `status` (its response when OK) and hands it back to
// gRPC, which owns it until OnDone.
template <typename Call>
grpc::ServerUnaryReactor* Reply(Call* call, const absl::Status& status) {
  call->Reply(status);
  return call;
}

// The request of a server-streaming call, parsed from its bytes.
template <typename Request>
absl::Status ParseStreamRequest(absl::string_view method, const grpc::ByteBuffer& bytes,
                                Request* request) {
  if (ParseRawMessage(bytes, request)) return absl::OkStatus();
  return UnparsableRequest(method, request->GetTypeName(), bytes.Length());
}

// UNIMPLEMENTED for a method whose work arrives with `feature`.
inline absl::Status NotYet(absl::string_view method, absl::string_view feature) {
  return absl::UnimplementedError(absl::StrCat(method, " arrives with the ", feature, " issue"));
}

}  // namespace locus::server::internal

#endif  // LOCUS_SERVER_INTERNAL_CALL_REPLIES_H_
