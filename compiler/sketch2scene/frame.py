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
    """Points or directions from the Unity frame (left-handed, Y up) to the right-handed Y-up frame
    of glTF and USD, and back: x negated.

    Parameters
    ----------
    points : (..., 3) array_like of float
        x, y, z, meters (directions: unitless).
    dtype : np.float64 or np.float32
        The output's type (the mirror is exact: float32 is float64 rounded once).

    Returns
    -------
    (..., 3) dtype
        (-x, y, z).
    """
    return np.asarray(points, dtype=dtype) * _MIRROR.astype(dtype)


def unity_to_rh_quat(quat_xyzw: np.ndarray) -> np.ndarray:
    """Unit quaternions from the Unity frame to the right-handed Y-up frame, and back.

    Parameters
    ----------
    quat_xyzw : (..., 4) array_like of float
        x, y, z, w.

    Returns
    -------
    (..., 4) float64
        (x, -y, -z, w), a copy.
    """
    q = np.array(quat_xyzw, dtype=np.float64)
    q[..., 1] *= -1.0
    q[..., 2] *= -1.0
    return q


def unity_to_rh_faces(faces: np.ndarray) -> np.ndarray:
    """Triangle indices with the winding reversed, as the mirror between the Unity and right-handed
    frames flips orientation.

    Parameters
    ----------
    faces : (F, 3) array_like of int
        Vertex indices.

    Returns
    -------
    (F, 3) ndarray
        Each triangle's indices in reverse order, faces' dtype, a copy.
    """
    return np.asarray(faces)[:, ::-1].copy()


def yaw_to_unity_quat(yaw_rad: float) -> list[float]:
    """Rotation about +Y (Unity: clockwise seen from above, x toward -z) as x, y, z, w."""
    half = 0.5 * float(yaw_rad)
    return [0.0, float(np.sin(half)), 0.0, float(np.cos(half))]


def quat_to_matrix(quat_xyzw) -> np.ndarray:
    """The rotation matrix of a unit quaternion, acting on column vectors of the same frame (for a
    Unity quaternion: Unity-frame points).

    Parameters
    ----------
    quat_xyzw : sequence of 4 float
        x, y, z, w.

    Returns
    -------
    (3, 3) float64
        R such that R @ p rotates the point p.
    """
    x, y, z, w = (float(v) for v in quat_xyzw)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


# Unreal: left-handed like Unity, Z up, centimeters. The mapping is the one Unreal's
# glTF importer gives a .glb asset (UE (X, Y, Z) = glTF (x, z, y)) composed with the
# glTF mirror: UE = 100 * (-x, z, y)_unity, a proper rotation (no mirror).
_UNREAL = np.array([[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]])


def unity_to_unreal_points(points_m: np.ndarray) -> np.ndarray:
    """Points from Unity meters (left-handed, Y up) to Unreal centimeters (left-handed, Z up).

    Parameters
    ----------
    points_m : (..., 3) array_like of float
        x, y, z in meters, Unity frame.

    Returns
    -------
    (..., 3) float64
        Unreal (X, Y, Z) = 100 (-x, z, y), centimeters.
    """
    return 100.0 * np.asarray(points_m, dtype=np.float64) @ _UNREAL.T


def unity_to_unreal_quat(quat_xyzw: np.ndarray) -> np.ndarray:
    """Unit quaternions from Unity to Unreal FQuat: the axis rotated like a point (the mapping has determinant +1).

    Parameters
    ----------
    quat_xyzw : (..., 4) array_like of float
        x, y, z, w, Unity frame.

    Returns
    -------
    (..., 4) float64
        X, Y, Z, W: (-x, z, y, w).
    """
    q = np.asarray(quat_xyzw, dtype=np.float64)
    return np.concatenate([q[..., :3] @ _UNREAL.T, q[..., 3:]], axis=-1)


def unity_to_unreal_scale(scale_xyz: np.ndarray) -> np.ndarray:
    """A Unity local scale as the scale of the asset's Unreal mesh axes (X = -x, Y = z, Z = y).

    Parameters
    ----------
    scale_xyz : (..., 3) array_like of float
        Unity x, y, z scale factors (unitless).

    Returns
    -------
    (..., 3) float64
        (x, z, y).
    """
    s = np.asarray(scale_xyz, dtype=np.float64)
    return s[..., [0, 2, 1]]
