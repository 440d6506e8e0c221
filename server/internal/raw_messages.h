#ifndef LOCUS_SERVER_INTERNAL_RAW_MESSAGES_H_
#define LOCUS_SERVER_INTERNAL_RAW_MESSAGES_H_

#include <cstddef>
#include <functional>
#include <string>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "google/protobuf/message_lite.h"
#include "grpcpp/grpcpp.h"
#include "grpcpp/impl/codegen/proto_utils.h"  // SerializationTraits of protobuf messages
#include "server/status_conversion.h"

namespace locus::server::internal {

// The service takes every request as raw bytes and parses it itself (its
// methods are marked raw): gRPC's own parsing answers a unary request that
// does not parse with UNIMPLEMENTED and no message, and ends a stream at
// such a message as if the client had half-closed it.

// Parses `bytes` into `message`; false when they are not one.
bool ParseRawMessage(const grpc::ByteBuffer& bytes, google::protobuf::MessageLite* message);
// Serializes `message` into `bytes`; false when it cannot be (over 2 GiB).
bool SerializeRawMessage(const google::protobuf::MessageLite& message, grpc::ByteBuffer* bytes);
// INVALID_ARGUMENT: "<method>: the request (N bytes) does not parse as a
// <type_name> message".
absl::Status UnparsableRequest(absl::string_view method, absl::string_view type_name,
                               std::size_t bytes);

// A unary call over raw bytes: the request parsed on construction, the
// response serialized by Reply. Lifetime: gRPC owns it from the handler's
// return until OnDone, which runs `on_done` (if set) and deletes it.
template <typename Request, typename Response>
class ParsedUnaryCall final : public grpc::ServerUnaryReactor {
 public:
  // When `access` is not OK (the caller may not make the call) the call is
  // finished at once with it, unparsed; when `request_bytes` do not parse
  // as a Request, with UnparsableRequest. Either way parsed() is false:
  // return it as is. `response_bytes` is gRPC's, valid until OnDone.
  ParsedUnaryCall(absl::string_view method, const absl::Status& access,
                  const grpc::ByteBuffer& request_bytes, grpc::ByteBuffer* response_bytes)
      : method_(method), response_bytes_(response_bytes) {
    if (!access.ok()) {
      Finish(ToGrpcStatus(access));
      return;
    }
    parsed_ = ParseRawMessage(request_bytes, &request_);
    if (!parsed_) {
      Finish(
          ToGrpcStatus(UnparsableRequest(method_, request_.GetTypeName(), request_bytes.Length())));
    }
  }

  bool parsed() const { return parsed_; }
  const Request& request() const { return request_; }
  Response* response() { return &response_; }
  // Runs in OnDone (set it before Reply).
  void RunOnDone(std::function<void()> on_done) { on_done_ = std::move(on_done); }

  // Finishes the call with `status`, sending response() when it is OK. Once,
  // from any thread; the call may be gone when it returns.
  void Reply(const absl::Status& status) {
    if (!status.ok()) {
      Finish(ToGrpcStatus(status));
      return;
    }
    const bool serialized = SerializeRawMessage(response_, response_bytes_);
    Response().Swap(&response_);  // the bytes are what is sent: free the message now
    Finish(serialized ? grpc::Status::OK
                      : grpc::Status(grpc::StatusCode::INTERNAL,
                                     method_ + ": the response could not be serialized"));
  }

  void OnDone() override {
    if (on_done_) on_done_();
    delete this;
  }

 private:
  ~ParsedUnaryCall() override = default;

  const std::string method_;
  grpc::ByteBuffer* const response_bytes_;
  Request request_;
  Response response_;
  bool parsed_ = false;
  std::function<void()> on_done_;
};

}  // namespace locus::server::internal

#endif  // LOCUS_SERVER_INTERNAL_RAW_MESSAGES_H_
