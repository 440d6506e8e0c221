"""Tagged range + reflectance frames (locus.v1.Frame) from numpy arrays."""

from __future__ import annotations

import dataclasses
from typing import Sequence, Tuple

import numpy as np

from locus.geometry import Pose
from locus.v1 import frame_pb2, geometry_pb2


@dataclasses.dataclass(frozen=True)
class RangeConversion:
    """range_m = offset_m + scale_m_per_count * counts, folded modulo the ambiguity interval;
    range_stddev_m is the scanner's declared one-sigma precision."""

    offset_m: float = 0.0
    scale_m_per_count: float = 40.0 / 4096
    ambiguity_interval_m: float = 40.0
    range_stddev_m: float = 0.1


@dataclasses.dataclass(frozen=True)
class Leg:
    """A foot in the body frame (m) and whether it bears on the ground; for leg masking,
    optionally the leg's geometry: the capsule of radius_m (m, 0 = not given) from the hip
    (body frame, m) to the foot. A frame holds any number of legs, none for a wheeled
    robot."""

    foot_in_body_m: Tuple[float, float, float]
    in_contact: bool = True
    hip_in_body_m: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    radius_m: float = 0.0


def make_frame(source_id: str, frame_id: int, acquired_ns: int, range_counts: np.ndarray,
               reflectance: np.ndarray, body_in_world: Pose, sensor_in_body: Pose,
               legs: Sequence[Leg], conversion: RangeConversion = RangeConversion(),
               azimuth_fov_rad: float = np.pi / 3, elevation_fov_rad: float = np.pi / 3,
               sensor_temperature_c: float = 20.0) -> frame_pb2.Frame:
    """A frame from (rows, cols) arrays of 12-bit range counts and reflectance (0 = no
    return), row 0 at the top. sensor_in_world is composed here as
    body_in_world * sensor_in_body, as the server requires."""
    counts = np.asarray(range_counts)
    refl = np.asarray(reflectance)
    if counts.ndim != 2 or counts.shape != refl.shape:
        raise ValueError(f"range_counts {counts.shape} and reflectance {refl.shape} must be the "
                         "same (rows, cols) shape")
    for name, values in (("range_counts", counts), ("reflectance", refl)):
        if values.size and (values.min() < 0 or values.max() > 4095):
            raise ValueError(f"{name}: 12-bit counts must lie in [0, 4095]")
    rows, cols = counts.shape
    return frame_pb2.Frame(
        source_id=source_id, frame_id=frame_id, acquired_ns=acquired_ns,
        scanner=frame_pb2.ScannerModel(rows=rows, cols=cols, azimuth_fov_rad=azimuth_fov_rad,
                                       elevation_fov_rad=elevation_fov_rad),
        range_conversion=frame_pb2.RangeConversion(
            offset_m=conversion.offset_m, scale_m_per_count=conversion.scale_m_per_count,
            ambiguity_interval_m=conversion.ambiguity_interval_m,
            range_stddev_m=conversion.range_stddev_m),
        range_counts=counts.astype("<u2").tobytes(),
        reflectance=refl.astype("<u2").tobytes(),
        robot=frame_pb2.RobotState(
            body_in_world=body_in_world.to_proto(),
            legs=[frame_pb2.LegState(
                foot_in_body_m=geometry_pb2.Vector3(x=leg.foot_in_body_m[0],
                                                    y=leg.foot_in_body_m[1],
                                                    z=leg.foot_in_body_m[2]),
                in_contact=leg.in_contact,
                hip_in_body_m=geometry_pb2.Vector3(x=leg.hip_in_body_m[0],
                                                   y=leg.hip_in_body_m[1],
                                                   z=leg.hip_in_body_m[2]),
                radius_m=leg.radius_m) for leg in legs]),
        sensor_in_body=sensor_in_body.to_proto(),
        sensor_in_world=(body_in_world * sensor_in_body).to_proto(),
        sensor_temperature_c=sensor_temperature_c)
