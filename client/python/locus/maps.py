"""Elevation maps as numpy arrays, and map requests from Python values."""

from __future__ import annotations

import dataclasses
from typing import Optional, Sequence, Tuple

import numpy as np

from locus.geometry import Pose
from locus.v1 import elevation_map_pb2, geometry_pb2

UNKNOWN = elevation_map_pb2.CELL_LABEL_UNKNOWN
OCCLUDED = elevation_map_pb2.CELL_LABEL_OCCLUDED
KNOWN = elevation_map_pb2.CELL_LABEL_KNOWN

_FRAMES = {
    "world": elevation_map_pb2.REFERENCE_FRAME_WORLD,
    "body": elevation_map_pb2.REFERENCE_FRAME_BODY_CURRENT,
    "body_at": elevation_map_pb2.REFERENCE_FRAME_BODY_AT,
    "custom": elevation_map_pb2.REFERENCE_FRAME_CUSTOM,
}
_POLICIES = {"newest": elevation_map_pb2.MAP_POLICY_NEWEST,
             "fused": elevation_map_pb2.MAP_POLICY_FUSED}


@dataclasses.dataclass
class ElevationMap:
    """A rows x cols grid, axis-aligned in the map frame: row r along +y, col c along +x,
    cell (r, c) centred at origin_m + ((c + 0.5), (r + 0.5)) * resolution_m.

    Layers are (rows, cols) arrays: `elevation_m` and `stddev_m` (float32, KNOWN cells,
    NaN elsewhere), `upper_bound_m` (float32, OCCLUDED cells, NaN elsewhere), `label`
    (uint8: UNKNOWN, OCCLUDED, KNOWN). Heights are along the map frame's z, in metres.
    """

    elevation_m: np.ndarray
    upper_bound_m: np.ndarray
    stddev_m: np.ndarray
    label: np.ndarray
    origin_m: Tuple[float, float]
    resolution_m: float
    reference_frame: str
    map_in_world: Pose
    stats: dict

    @property
    def shape(self) -> Tuple[int, int]:
        return self.label.shape

    def cell_centres_m(self) -> Tuple[np.ndarray, np.ndarray]:
        """(x, y) of every cell centre in the map frame, each a (rows, cols) array."""
        rows, cols = self.shape
        x = self.origin_m[0] + (np.arange(cols) + 0.5) * self.resolution_m
        y = self.origin_m[1] + (np.arange(rows) + 0.5) * self.resolution_m
        return np.meshgrid(x, y)

    @staticmethod
    def from_proto(reply: elevation_map_pb2.ElevationMap) -> "ElevationMap":
        shape = (reply.rows, reply.cols)

        def layer(data: bytes, dtype: str) -> np.ndarray:
            return np.frombuffer(data, dtype=dtype).reshape(shape).copy()

        frame_names = {value: name for name, value in _FRAMES.items()}
        s = reply.stats
        return ElevationMap(
            elevation_m=layer(reply.elevation_m, "<f4"),
            upper_bound_m=layer(reply.upper_bound_m, "<f4"),
            stddev_m=layer(reply.stddev_m, "<f4"),
            label=layer(reply.label, "u1"),
            origin_m=(reply.origin_m.x_m, reply.origin_m.y_m),
            resolution_m=reply.resolution_m,
            reference_frame=frame_names.get(reply.reference_frame, "unspecified"),
            map_in_world=Pose.from_proto(reply.map_in_world),
            stats={"images_examined": s.images_examined, "subimages_used": s.subimages_used,
                   "cells_unknown": s.cells_unknown, "cells_occluded": s.cells_occluded,
                   "cells_known": s.cells_known, "compute_ms": s.compute_ms})


def map_request(polygon: Sequence[Tuple[float, float]], resolution_m: float, frame: str = "world",
                pose_in_world: Optional[Pose] = None,
                band_m: Optional[Tuple[float, float]] = None, policy: str = "newest",
                max_images: int = 0, source_id: str = "") -> elevation_map_pb2.MapRequest:
    """A locus.v1.MapRequest. `frame` is one of world, body (the newest stored body pose),
    body_at or custom (both need `pose_in_world`); `policy` newest or fused; `band_m` the
    (min, max) heights searched along the map frame's z (None: the server's default)."""
    if frame not in _FRAMES:
        raise ValueError(f"frame: {frame!r} is not one of {sorted(_FRAMES)}")
    if policy not in _POLICIES:
        raise ValueError(f"policy: {policy!r} is not one of {sorted(_POLICIES)}")
    request = elevation_map_pb2.MapRequest(
        polygon=[geometry_pb2.Point2(x_m=float(x), y_m=float(y)) for x, y in polygon],
        resolution_m=resolution_m, reference_frame=_FRAMES[frame], policy=_POLICIES[policy],
        max_images=max_images, source_id=source_id)
    if pose_in_world is not None:
        request.pose_in_world.CopyFrom(pose_in_world.to_proto())
    if band_m is not None:
        request.band.min_m, request.band.max_m = band_m
    return request
