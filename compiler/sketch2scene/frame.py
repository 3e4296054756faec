"""The one place that converts between the bundle's Unity frame and right-handed frames.

Bundle frame = Unity's: X east, Y up, Z north, meters, left-handed. glTF and USD are
right-handed with Y up; like glTFast we mirror the X axis: x_rh = -x_unity. A mirror
maps a rotation quaternion (x, y, z, w) to (x, -y, -z, w) and reverses triangle winding.
The mapping is its own inverse, so the same functions convert both ways.
"""
from __future__ import annotations

import numpy as np

_MIRROR = np.array([-1.0, 1.0, 1.0])


def unity_to_rh_points(points: np.ndarray, dtype=np.float64) -> np.ndarray:
    """Points or directions, shape (..., 3), Unity frame -> right-handed Y-up (and back),
    as float64 or float32 (the mirror is exact: float32 is float64 rounded once)."""
    return np.asarray(points, dtype=dtype) * _MIRROR.astype(dtype)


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


def quat_to_matrix(quat_xyzw) -> np.ndarray:
    """3x3 rotation matrix of a unit quaternion (x, y, z, w), acting on column vectors
    of the same frame (for a Unity quaternion: Unity-frame points)."""
    x, y, z, w = (float(v) for v in quat_xyzw)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
