"""Poses and the scanner geometry, as the locus.v1 wire contract states them.

Right-handed frames, metres, radians. A pose named `a_in_b` takes points from
frame a to frame b: p_b = R * p_a + t. Quaternions are (w, x, y, z), unit.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Sequence, Tuple

import numpy as np

from locus.v1 import geometry_pb2


@dataclasses.dataclass(frozen=True)
class Pose:
    """A rigid transform `a_in_b`: rotation (unit quaternion w, x, y, z) then translation (m)."""

    translation_m: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    rotation_wxyz: Tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)

    @staticmethod
    def from_rpy(translation_m: Sequence[float], roll_rad: float = 0.0, pitch_rad: float = 0.0,
                 yaw_rad: float = 0.0) -> "Pose":
        """R = Rz(yaw) * Ry(pitch) * Rx(roll)."""
        cr, sr = math.cos(roll_rad / 2), math.sin(roll_rad / 2)
        cp, sp = math.cos(pitch_rad / 2), math.sin(pitch_rad / 2)
        cy, sy = math.cos(yaw_rad / 2), math.sin(yaw_rad / 2)
        q = (cy * cp * cr + sy * sp * sr, cy * cp * sr - sy * sp * cr,
             cy * sp * cr + sy * cp * sr, sy * cp * cr - cy * sp * sr)
        return Pose(tuple(float(v) for v in translation_m), q)

    def rotation_matrix(self) -> np.ndarray:
        w, x, y, z = self.rotation_wxyz
        return np.array([
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ])

    def transform(self, points: np.ndarray) -> np.ndarray:
        """Points (..., 3) from frame a to frame b."""
        return np.asarray(points) @ self.rotation_matrix().T + np.asarray(self.translation_m)

    def __mul__(self, other: "Pose") -> "Pose":
        """self * other: apply `other`, then `self` (b_in_c * a_in_b = a_in_c)."""
        w1, x1, y1, z1 = self.rotation_wxyz
        w2, x2, y2, z2 = other.rotation_wxyz
        q = (w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
             w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2)
        t = self.transform(np.asarray(other.translation_m))
        return Pose(tuple(float(v) for v in t), q)

    def to_proto(self) -> geometry_pb2.Pose:
        w, x, y, z = self.rotation_wxyz
        tx, ty, tz = self.translation_m
        return geometry_pb2.Pose(
            translation_m=geometry_pb2.Vector3(x=tx, y=ty, z=tz),
            rotation=geometry_pb2.Quaternion(w=w, x=x, y=y, z=z))

    @staticmethod
    def from_proto(pose: geometry_pb2.Pose) -> "Pose":
        t, q = pose.translation_m, pose.rotation
        return Pose((t.x, t.y, t.z), (q.w, q.x, q.y, q.z))

