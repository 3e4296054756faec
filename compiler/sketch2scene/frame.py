"""The one place that converts between the bundle's Unity frame and right-handed frames.

Bundle frame = Unity's: X east, Y up, Z north, meters, left-handed. glTF and USD are
right-handed with Y up; like glTFast we mirror the X axis: x_rh = -x_unity. A mirror
maps a rotation quaternion (x, y, z, w) to (x, -y, -z, w) and reverses triangle winding.
The mapping is its own inverse, so the same functions convert both ways.
"""
from __future__ import annotations

import numpy as np

_MIRROR = np.array([-1.0, 1.0, 1.0])


def unity_to_rh_points(points: np.ndarray) -> np.ndarray:
    """Points or directions, shape (..., 3), Unity frame -> right-handed Y-up (and back)."""
    return np.asarray(points, dtype=np.float64) * _MIRROR


def unity_to_rh_quat(quat_xyzw: np.ndarray) -> np.ndarray:
    """Unit quaternions (..., 4) as x, y, z, w: Unity frame -> right-handed Y-up (and back)."""
    q = np.array(quat_xyzw, dtype=np.float64)
    q[..., 1] *= -1.0
    q[..., 2] *= -1.0
    return q


def unity_to_rh_faces(faces: np.ndarray) -> np.ndarray:
    """Triangle indices (F, 3): reverse the winding, as the mirror flips orientation."""
    return np.asarray(faces)[:, ::-1].copy()


def yaw_to_unity_quat(yaw_rad: float) -> list[float]:
    """Rotation about +Y (Unity: clockwise seen from above, x toward -z) as x, y, z, w."""
    half = 0.5 * float(yaw_rad)
    return [0.0, float(np.sin(half)), 0.0, float(np.cos(half))]
