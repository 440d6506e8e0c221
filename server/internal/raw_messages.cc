#include "server/internal/raw_messages.h"

#include "absl/strings/str_cat.h"

namespace locus::server::internal {

bool ParseRawMessage(const grpc::ByteBuffer& bytes, google::protobuf::MessageLite* message) {
  // Deserialize empties the buffer it reads; a copy shares the slices.
  grpc::ByteBuffer copy(bytes);
  return grpc::SerializationTraits<google::protobuf::MessageLite>::Deserialize(&copy, message).ok();
}

bool SerializeRawMessage(const google::protobuf::MessageLite& message, grpc::ByteBuffer* bytes) {
  bytes->Clear();  // gRPC's writer asserts an empty buffer (one a write reused)
  bool own_buffer = false;
  return grpc::SerializationTraits<google::protobuf::MessageLite>::Serialize(message, bytes,
                                                                             &own_buffer)
      .ok();
}

absl::Status UnparsableRequest(absl::string_view method, absl::string_view type_name,
                               std::size_t bytes) {
  return absl::InvalidArgumentError(absl::StrCat(
      method, ": the request (", bytes, " bytes) does not parse as a ", type_name, " message"));
}

}  // namespace locus::server::internal
