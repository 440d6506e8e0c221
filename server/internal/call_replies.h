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

// FAILED_PRECONDITION for a method whose part of the server this one was
// built without (a TerrainMapService given no registry for it).
inline absl::Status NotServed(absl::string_view method, absl::string_view feature) {
  return absl::FailedPreconditionError(
      absl::StrCat(method, ": this server runs without ", feature));
}

}  // namespace locus::server::internal

#endif  // LOCUS_SERVER_INTERNAL_CALL_REPLIES_H_
