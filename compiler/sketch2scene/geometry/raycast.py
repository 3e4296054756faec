"""First hits of parallel rays on triangle meshes (trimesh + Embree when present)."""
from __future__ import annotations

import numpy as np
import trimesh

RAY_CHUNK = 1 << 20


def face_hits(mesh: trimesh.Trimesh, origins: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """The first face each of a set of parallel rays hits (Embree when present).

    Parameters
    ----------
    mesh : trimesh.Trimesh
    origins : (N, 3) float64
        The rays' starts, in the mesh's units.
    direction : (3,) float64
        The one direction of every ray.

    Returns
    -------
    (N,) int64
        Index into mesh.faces, -1 for a miss.
    """
    intersector = trimesh.ray.ray_pyembree.RayMeshIntersector(mesh) if trimesh.ray.has_embree else mesh.ray
    out = np.full(len(origins), -1, np.int64)
    for lo in range(0, len(origins), RAY_CHUNK):
        o = origins[lo : lo + RAY_CHUNK]
        out[lo : lo + RAY_CHUNK] = intersector.intersects_first(o, np.broadcast_to(direction, o.shape))
    return out
