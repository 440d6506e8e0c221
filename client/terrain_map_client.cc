#include "client/terrain_map_client.h"

#include <arpa/inet.h>
#include <netinet/in.h>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "client/map_pushback.h"
#include "client/status_conversion.h"
#include "grpc/grpc.h"
#include "grpcpp/client_context.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "grpcpp/support/channel_arguments.h"
#include "proto/conversions.h"
#include "proto/status_details.h"

namespace locus::client {
namespace {

void SetDeadline(grpc::ClientContext& context, absl::Duration deadline) {
  context.set_deadline(absl::ToChronoTime(absl::Now() + deadline));
}

// A call of this client: its deadline, and waiting for the channel if asked.
void PrepareCall(grpc::ClientContext& context, absl::Duration deadline,
                 const ClientOptions& options) {
  SetDeadline(context, deadline);
  context.set_wait_for_ready(options.wait_for_ready);
}

// The gRPC target of `address` and whether calls go round robin: a list
// "IP:PORT,IP:PORT" of replicas becomes gRPC's static "ipv4:" target, a
// "dns:///NAME:PORT" name keeps every address it resolves to (a headless
// Service); both spread calls over the replicas. Anything else is one
// server, as given.
absl::StatusOr<std::pair<std::string, bool>> ChannelTarget(const std::string& address) {
  if (address.starts_with("dns:")) return std::make_pair(address, true);
  if (address.find(',') == std::string::npos) return std::make_pair(address, false);
  std::string target = "ipv4:";
  for (absl::string_view replica : absl::StrSplit(address, ',')) {
    const std::size_t colon = replica.rfind(':');
    int port = 0;
    in_addr ip{};
    if (colon == absl::string_view::npos ||
        ::inet_pton(AF_INET, std::string(replica.substr(0, colon)).c_str(), &ip) != 1 ||
        !absl::SimpleAtoi(replica.substr(colon + 1), &port) || port <= 0 || port > 65535) {
      return absl::InvalidArgumentError(
          absl::StrCat("address: a list of replicas takes IPv4:PORT entries, got \"", replica,
                       "\" (for names, use dns:///NAME:PORT)"));
    }
    absl::StrAppend(&target, target.size() > 5 ? "," : "", replica);
  }
  return std::make_pair(target, true);
}

}  // namespace

const char kReadRetryServiceConfig[] = R"json({"methodConfig": [{
  "name": [
    {"service": "locus.v1.TerrainMapService", "method": "GetElevationMap"},
    {"service": "locus.v1.TerrainMapService", "method": "GetSubimages"},
    {"service": "locus.v1.TerrainMapService", "method": "GetStats"},
    {"service": "locus.v1.TerrainMapService", "method": "GetCompensation"},
    {"service": "locus.v1.TerrainMapService", "method": "GetCalibration"}],
  "retryPolicy": {"maxAttempts": 4, "initialBackoff": "0.1s", "maxBackoff": "1s",
                  "backoffMultiplier": 2, "retryableStatusCodes": ["UNAVAILABLE"]}}]})json";

TerrainMapClient::TerrainMapClient(std::shared_ptr<grpc::Channel> channel, ClientOptions options)
    : channel_(std::move(channel)),
      stub_(v1::TerrainMapService::NewStub(channel_)),
      options_(std::move(options)) {}

absl::StatusOr<std::unique_ptr<TerrainMapClient>> TerrainMapClient::Connect(
    std::string address, const ClientOptions& options) {
  if (address.empty()) return absl::InvalidArgumentError("address: empty");
  if (options.max_receive_message_bytes <= 0 || options.max_send_message_bytes <= 0) {
    return absl::InvalidArgumentError("max_receive/send_message_bytes: must be > 0");
  }
  if (absl::Status security = CheckClientSecurity(options.security); !security.ok()) {
    return security;
  }
  // Pings closer than locus-server accepts get the connection closed
  // ("too many pings"), which would end the very calls keepalive protects.
  if (options.keepalive_time < kMinKeepaliveTime) {
    return absl::InvalidArgumentError(
        absl::StrCat("keepalive_time: must be at least ", absl::FormatDuration(kMinKeepaliveTime),
                     " (locus-server's least interval between pings), got ",
                     absl::FormatDuration(options.keepalive_time)));
  }
  if (options.map_pushback.max_attempts < 1) {
    return absl::InvalidArgumentError(absl::StrCat("map_pushback.max_attempts: must be >= 1, got ",
                                                   options.map_pushback.max_attempts));
  }
  if (options.keepalive_timeout <= absl::ZeroDuration()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "keepalive_timeout: must be > 0, got ", absl::FormatDuration(options.keepalive_timeout)));
  }
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(options.max_receive_message_bytes);
  args.SetMaxSendMessageSize(options.max_send_message_bytes);
  args.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS,
              static_cast<int>(absl::ToInt64Milliseconds(options.initial_reconnect_backoff)));
  args.SetInt(GRPC_ARG_MIN_RECONNECT_BACKOFF_MS,
              static_cast<int>(absl::ToInt64Milliseconds(options.initial_reconnect_backoff)));
  args.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS,
              static_cast<int>(absl::ToInt64Milliseconds(options.max_reconnect_backoff)));
  if (options.keepalive_time != absl::InfiniteDuration()) {
    args.SetInt(GRPC_ARG_KEEPALIVE_TIME_MS,
                static_cast<int>(absl::ToInt64Milliseconds(options.keepalive_time)));
    args.SetInt(GRPC_ARG_KEEPALIVE_TIMEOUT_MS,
                static_cast<int>(absl::ToInt64Milliseconds(options.keepalive_timeout)));
    args.SetInt(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS, 0);
    args.SetInt(GRPC_ARG_HTTP2_MAX_PINGS_WITHOUT_DATA, 0);  // an idle watch keeps pinging
  }
  absl::StatusOr<std::pair<std::string, bool>> target = ChannelTarget(address);
  if (!target.ok()) return target.status();
  // The service config: round robin over replicas, the read retries.
  std::string service_config = options.retry_reads ? kReadRetryServiceConfig : "{}";
  if (target->second) {
    service_config.insert(1, service_config.size() > 2
                                 ? R"("loadBalancingConfig": [{"round_robin": {}}], )"
                                 : R"("loadBalancingConfig": [{"round_robin": {}}])");
  }
  args.SetInt(GRPC_ARG_ENABLE_RETRIES, options.retry_reads ? 1 : 0);
  if (service_config != "{}") args.SetServiceConfigJSON(service_config);
  std::shared_ptr<grpc::Channel> channel = grpc::experimental::CreateCustomChannelWithInterceptors(
      target->first, MakeChannelCredentials(options.security), args,
      MakeClientInterceptors(options.security));
  if (channel == nullptr) {
    return absl::InvalidArgumentError(
        absl::StrCat("address: cannot create a channel to ", address));
  }
  auto client = std::make_unique<TerrainMapClient>(std::move(channel), options);
  client->target_ = std::move(address);
  return client;
}

absl::Status TerrainMapClient::WaitForReady(absl::Duration timeout) {
  // A cheap call that waits for the channel, rather than the channel's
  // connectivity state: in-process channels have none, and an answer proves
  // the service itself is up.
  grpc::ClientContext context;
  SetDeadline(context, timeout);
  context.set_wait_for_ready(true);
  v1::Stats reply;
  const grpc::Status status = stub_->GetStats(&context, v1::StatsRequest(), &reply);
  switch (status.error_code()) {
    case grpc::StatusCode::DEADLINE_EXCEEDED:
    case grpc::StatusCode::UNAVAILABLE:
      return absl::DeadlineExceededError(absl::StrCat("server at ", target_, " not ready within ",
                                                      absl::FormatDuration(timeout), ": ",
                                                      status.error_message()));
    default:
      return absl::OkStatus();  // it answered, even if not OK
  }
}

namespace {

// The time to come back a refusal carries: its RetryInfo (FromGrpcStatus
// records it), else gRPC's grpc-retry-pushback-ms trailer.
absl::Status WithPushback(absl::Status status, const grpc::ClientContext& context) {
  if (status.ok() || proto::RetryDelayOf(status).has_value()) return status;
  const auto& trailers = context.GetServerTrailingMetadata();
  const auto it = trailers.find(proto::kRetryPushbackMetadataKey);
  if (it == trailers.end()) return status;
  int64_t ms = 0;
  if (!absl::SimpleAtoi(absl::string_view(it->second.data(), it->second.size()), &ms) || ms < 0) {
    return status;
  }
  return proto::WithRetryDelay(std::move(status), absl::Milliseconds(ms));
}

}  // namespace

absl::StatusOr<ElevationMapReply> TerrainMapClient::GetElevationMap(const v1::MapRequest& request,
                                                                    absl::Duration deadline) {
  const absl::Time end = absl::Now() + deadline;
  for (int attempts = 1;; ++attempts) {
    grpc::ClientContext context;
    PrepareCall(context, end - absl::Now(), options_);
    v1::ElevationMap reply;
    const grpc::Status status = stub_->GetElevationMap(&context, request, &reply);
    if (status.ok()) return ElevationMapReplyFromProto(reply, "GetElevationMap");
    absl::Status refused = WithPushback(FromGrpcStatus(status, "GetElevationMap"), context);
    const std::optional<absl::Duration> wait =
        PushbackWait(refused, attempts, end - absl::Now(), options_.map_pushback, PushbackDraw());
    if (!wait.has_value()) return refused;
    absl::SleepFor(*wait);
  }
}

std::unique_ptr<ElevationMapWatch> TerrainMapClient::WatchElevationMap(
    const v1::MapRequest& request) {
  return ElevationMapWatch::Start(*stub_, request);
}

absl::StatusOr<std::vector<core::Subimage>> TerrainMapClient::GetSubimages(
    const v1::SubimageRequest& request, absl::Duration deadline) {
  grpc::ClientContext context;
  PrepareCall(context, deadline, options_);
  std::unique_ptr<grpc::ClientReader<v1::Subimage>> reader = stub_->GetSubimages(&context, request);
  std::vector<core::Subimage> subimages;
  v1::Subimage message;
  absl::Status decode_error;
  while (reader->Read(&message)) {
    if (!decode_error.ok()) continue;  // drain the stream to get its status
    absl::StatusOr<core::Subimage> subimage = proto::SubimageFromProto(message);
    if (!subimage.ok()) {
      decode_error = subimage.status();
      context.TryCancel();
      continue;
    }
    subimages.push_back(*std::move(subimage));
  }
  const grpc::Status status = reader->Finish();
  if (!decode_error.ok()) {
    return absl::InternalError(
        absl::StrCat("GetSubimages: a subimage from the server does not "
                     "decode: ",
                     decode_error.message()));
  }
  if (!status.ok()) return FromGrpcStatus(status, "GetSubimages");
  return subimages;
}

absl::StatusOr<v1::Stats> TerrainMapClient::GetStats() {
  return GetStats(options_.default_deadline);
}

absl::StatusOr<v1::Stats> TerrainMapClient::GetStats(absl::Duration deadline) {
  grpc::ClientContext context;
  PrepareCall(context, deadline, options_);
  v1::Stats reply;
  const grpc::Status status = stub_->GetStats(&context, v1::StatsRequest(), &reply);
  if (!status.ok()) return FromGrpcStatus(status, "GetStats");
  return reply;
}

namespace {

// A unary call of `method` with the client's default deadline.
template <typename Request, typename Response>
absl::StatusOr<Response> CallUnary(grpc::Status (v1::TerrainMapService::Stub::*method)(
                                       grpc::ClientContext*, const Request&, Response*),
                                   v1::TerrainMapService::Stub& stub, const ClientOptions& options,
                                   const Request& request, std::string_view name) {
  grpc::ClientContext context;
  PrepareCall(context, options.default_deadline, options);
  Response reply;
  const grpc::Status status = (stub.*method)(&context, request, &reply);
  if (!status.ok()) return FromGrpcStatus(status, name);
  return reply;
}

}  // namespace

absl::StatusOr<v1::ReportFootContactsResponse> TerrainMapClient::ReportFootContacts(
    const v1::ReportFootContactsRequest& request) {
  return CallUnary(&v1::TerrainMapService::Stub::ReportFootContacts, *stub_, options_, request,
                   "ReportFootContacts");
}

absl::StatusOr<v1::Compensation> TerrainMapClient::GetCompensation(
    const v1::CompensationRequest& request) {
  return CallUnary(&v1::TerrainMapService::Stub::GetCompensation, *stub_, options_, request,
                   "GetCompensation");
}

absl::StatusOr<v1::Compensation> TerrainMapClient::ConfigureCompensation(
    const v1::ConfigureCompensationRequest& request) {
  return CallUnary(&v1::TerrainMapService::Stub::ConfigureCompensation, *stub_, options_, request,
                   "ConfigureCompensation");
}

absl::StatusOr<v1::Calibration> TerrainMapClient::GetCalibration(
    const v1::CalibrationRequest& request) {
  return CallUnary(&v1::TerrainMapService::Stub::GetCalibration, *stub_, options_, request,
                   "GetCalibration");
}

absl::StatusOr<v1::Calibration> TerrainMapClient::SetCalibration(
    const v1::SetCalibrationRequest& request) {
  return CallUnary(&v1::TerrainMapService::Stub::SetCalibration, *stub_, options_, request,
                   "SetCalibration");
}

}  // namespace locus::client
