#ifndef LOCUS_PROTO_WATCH_METADATA_H_
#define LOCUS_PROTO_WATCH_METADATA_H_

namespace locus::proto {

// WatchElevationMap: the server puts this key (value "1") in the initial
// metadata of a watch it has accepted, sent at once, before any map. A call
// refused at once (INVALID_ARGUMENT, RESOURCE_EXHAUSTED, UNAVAILABLE) ends
// without it, so a client can tell "the watch is live" from "the call ends".
inline constexpr char kWatchAcceptedMetadataKey[] = "locus-watch-accepted";

}  // namespace locus::proto

#endif  // LOCUS_PROTO_WATCH_METADATA_H_
