#ifndef LOCUS_PROTO_KEEPALIVE_POLICY_H_
#define LOCUS_PROTO_KEEPALIVE_POLICY_H_

namespace locus::proto {

// Clients may ping an open call this often (keepalive on a watch or a frame
// stream that carries no data for a while), and locus-server accepts it;
// gRPC's own server default, 5 min, would close their connection after two
// pings ("too many pings"). The client library refuses a shorter
// keepalive_time.
inline constexpr int kMinClientPingIntervalMs = 5000;

}  // namespace locus::proto

#endif  // LOCUS_PROTO_KEEPALIVE_POLICY_H_
