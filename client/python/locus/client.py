"""The Locus client: locus.v1.TerrainMapService over gRPC, with numpy results."""

from __future__ import annotations

import dataclasses
import json
import pathlib
from typing import Iterable, List, Optional

import grpc

from locus.maps import ElevationMap, map_request
from locus.v1 import frame_pb2, terrain_map_service_pb2
from locus.v1 import terrain_map_service_pb2_grpc

_SERVICE = "locus.v1.TerrainMapService"
# Reads are idempotent: gRPC retries them on UNAVAILABLE (a server restarting, a dropped
# connection) by its own policy, within the call's deadline.
_RETRIED_READS = ["GetElevationMap", "GetStats", "GetCompensation", "GetCalibration"]
_SERVICE_CONFIG = json.dumps({"methodConfig": [{
    "name": [{"service": _SERVICE, "method": m} for m in _RETRIED_READS],
    "retryPolicy": {"maxAttempts": 5, "initialBackoff": "0.1s", "maxBackoff": "2s",
                    "backoffMultiplier": 2, "retryableStatusCodes": ["UNAVAILABLE"]},
}]})
# The server's maps and frames exceed gRPC's 4 MiB default.
_MAX_RECEIVE_BYTES = 256 << 20
_MAX_SEND_BYTES = 128 << 20
# Long-lived streams (watch, frame upload) ping an idle connection; five minutes is what a
# gRPC server allows by default without a stream.
_KEEPALIVE_MS = 300_000


class LocusError(Exception):
    """A call that failed: `code` is the grpc.StatusCode, `message` the server's text (it
    names the offending field for a bad request)."""

    def __init__(self, code: grpc.StatusCode, message: str):
        super().__init__(f"{code.name}: {message}")
        self.code = code
        self.message = message


@dataclasses.dataclass(frozen=True)
class FrameAck:
    """The server's answer to one frame: code 0 once durably stored (`duplicate` when that
    key was stored before), else the gRPC code and message refusing it."""

    source_id: str
    frame_id: int
    code: int
    message: str
    duplicate: bool

    @property
    def stored(self) -> bool:
        return self.code == 0


def _tls_credentials(tls_ca: str, tls_cert: Optional[str],
                     tls_key: Optional[str]) -> grpc.ChannelCredentials:
    if (tls_cert is None) != (tls_key is None):
        raise ValueError("tls_cert, tls_key: give both (the client certificate and its key) "
                         "or neither")
    read = lambda path: pathlib.Path(path).read_bytes() if path is not None else None
    return grpc.ssl_channel_credentials(root_certificates=read(tls_ca),
                                        private_key=read(tls_key),
                                        certificate_chain=read(tls_cert))


def _error(e: grpc.RpcError) -> LocusError:
    return LocusError(e.code(), e.details() or "")


class MapWatch:
    """An open WatchElevationMap call, iterated for ElevationMaps. Iteration ends when the
    watch is cancelled; the server ending it (UNAVAILABLE at shutdown, INVALID_ARGUMENT for a
    bad request, RESOURCE_EXHAUSTED beyond its cap on watches) raises LocusError."""

    def __init__(self, call):
        self._call = call

    def wait_until_subscribed(self) -> None:
        """Returns once the server has accepted the watch (before any map); LocusError when
        it refused it."""
        try:
            accepted = dict(self._call.initial_metadata()).get("locus-watch-accepted")
        except grpc.RpcError as e:
            raise _error(e) from None
        if accepted != "1":
            code = self._call.code()
            raise LocusError(code or grpc.StatusCode.UNKNOWN, self._call.details() or "")

    def cancel(self) -> None:
        self._call.cancel()

    def __iter__(self) -> "MapWatch":
        return self

    def __next__(self) -> ElevationMap:
        try:
            return ElevationMap.from_proto(next(self._call))
        except grpc.RpcError as e:
            if e.code() == grpc.StatusCode.CANCELLED:
                raise StopIteration from None
            raise _error(e) from None

    def __enter__(self) -> "MapWatch":
        return self

    def __exit__(self, *exc) -> None:
        self.cancel()


class Client:
    """A connection to a locus-server at `address` ("host:port", or any gRPC target).

    Every call has a deadline (`timeout_s`, overridable per call). With `wait_for_ready`,
    calls wait for the server to become reachable (within their deadline) instead of
    failing at once with UNAVAILABLE. Errors raise LocusError.

    Security, as the C++ programs' flags: `tls_ca` (a PEM file: the server's CA; TLS),
    `tls_cert` and `tls_key` (PEM files: a client certificate for mutual TLS), or
    `credentials` (any grpc.ChannelCredentials) instead; `token` (the bearer token itself,
    sent as `authorization: Bearer ...` with every call, over plaintext loopback too) or
    `token_file` (a file holding it).
    """

    def __init__(self, address: str, timeout_s: float = 30.0, wait_for_ready: bool = False,
                 credentials: Optional[grpc.ChannelCredentials] = None,
                 token: Optional[str] = None, tls_ca: Optional[str] = None,
                 tls_cert: Optional[str] = None, tls_key: Optional[str] = None,
                 token_file: Optional[str] = None):
        options = [("grpc.max_receive_message_length", _MAX_RECEIVE_BYTES),
                   ("grpc.max_send_message_length", _MAX_SEND_BYTES),
                   ("grpc.enable_retries", 1), ("grpc.service_config", _SERVICE_CONFIG),
                   ("grpc.keepalive_time_ms", _KEEPALIVE_MS)]
        if tls_ca is not None:
            if credentials is not None:
                raise ValueError("tls_ca: give it or credentials, not both")
            credentials = _tls_credentials(tls_ca, tls_cert, tls_key)
        elif tls_cert is not None or tls_key is not None:
            raise ValueError("tls_cert, tls_key: a client certificate is for TLS: give tls_ca too")
        if token_file is not None:
            if token is not None:
                raise ValueError("token_file: give it or token, not both")
            token = pathlib.Path(token_file).read_text().strip()
            if not token:
                raise ValueError(f"token_file: {token_file!r} holds no token")
        if credentials is not None:
            self._channel = grpc.secure_channel(address, credentials, options)
        else:
            self._channel = grpc.insecure_channel(address, options)
        self._stub = terrain_map_service_pb2_grpc.TerrainMapServiceStub(self._channel)
        self._timeout_s = timeout_s
        self._wait_for_ready = wait_for_ready
        self._metadata = [("authorization", f"Bearer {token}")] if token else None

    def close(self) -> None:
        self._channel.close()

    def __enter__(self) -> "Client":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _call_options(self, timeout_s: Optional[float]) -> dict:
        return {"timeout": self._timeout_s if timeout_s is None else timeout_s,
                "wait_for_ready": self._wait_for_ready, "metadata": self._metadata}

    def get_elevation_map(self, polygon, resolution_m: float, frame: str = "world",
                          timeout_s: Optional[float] = None, **request) -> ElevationMap:
        """The elevation map of `polygon` (x, y vertices in the request frame, m) at
        `resolution_m`; further keywords as locus.maps.map_request (pose_in_world, band_m,
        policy, max_images, source_id)."""
        req = map_request(polygon, resolution_m, frame, **request)
        try:
            return ElevationMap.from_proto(
                self._stub.GetElevationMap(req, **self._call_options(timeout_s)))
        except grpc.RpcError as e:
            raise _error(e) from None

    def watch_elevation_map(self, polygon, resolution_m: float, frame: str = "world",
                            **request) -> "MapWatch":
        """A subscription to a region: iterate it for a fresh map each time a newly stored
        frame can see the region. Keywords as get_elevation_map (no deadline: a watch runs
        until cancelled or ended by the server)."""
        req = map_request(polygon, resolution_m, frame, **request)
        return MapWatch(self._stub.WatchElevationMap(req, wait_for_ready=self._wait_for_ready,
                                                     metadata=self._metadata))

    def send_frames(self, frames: Iterable[frame_pb2.Frame],
                    timeout_s: Optional[float] = None) -> List[FrameAck]:
        """Streams frames (locus.frames.make_frame) and returns one ack per frame, in order.
        A refused frame is an ack with its code and message; a failed stream raises
        LocusError (re-sending is harmless: the server is idempotent per key)."""
        try:
            acks = self._stub.StreamFrames(iter(frames), **self._call_options(timeout_s))
            return [FrameAck(a.source_id, a.frame_id, a.status.code, a.status.message,
                             a.duplicate) for a in acks]
        except grpc.RpcError as e:
            raise _error(e) from None

    def get_stats(self, timeout_s: Optional[float] = None) -> dict:
        """The server's counters (the paper's Table 1 and the store's), by field name."""
        try:
            stats = self._stub.GetStats(terrain_map_service_pb2.StatsRequest(),
                                        **self._call_options(timeout_s))
        except grpc.RpcError as e:
            raise _error(e) from None
        return {f.name: getattr(stats, f.name) for f in stats.DESCRIPTOR.fields}


__all__ = ["Client", "FrameAck", "LocusError", "MapWatch"]
