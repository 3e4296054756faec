"""First hits of parallel rays on triangle meshes (trimesh + Embree when present)."""
from __future__ import annotations

import numpy as np
import trimesh

RAY_CHUNK = 1 << 20


def cast(meshes: list[tuple[trimesh.Trimesh, int]], origins: np.ndarray, direction: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rays from origins (N, 3) along one direction (3,) against (mesh, kind) pairs:
    (t (N,), kind (N,) int64, face normal (N, 3)); t = NaN and kind = 0 for misses."""
    mesh = trimesh.util.concatenate([m for m, _ in meshes])
    kinds = np.concatenate([np.full(len(m.faces), k) for m, k in meshes])
    intersector = trimesh.ray.ray_pyembree.RayMeshIntersector(mesh) if trimesh.ray.has_embree else mesh.ray
    n = len(origins)
    t = np.full(n, np.nan)
    kind = np.zeros(n, np.int64)
    normal = np.zeros((n, 3))
    tri = mesh.triangles
    fn = mesh.face_normals
    for lo in range(0, n, RAY_CHUNK):
        o = origins[lo : lo + RAY_CHUNK]
        dirs = np.broadcast_to(direction, o.shape)
        face = intersector.intersects_first(o, dirs)
        hit = face >= 0
        f = face[hit]
        # Exact ray-plane distance of the hit triangle.
        nrm = fn[f]
        t_hit = np.einsum("ij,ij->i", nrm, tri[f, 0] - o[hit]) / (nrm @ direction)
        t[lo : lo + RAY_CHUNK][hit] = t_hit
        kind[lo : lo + RAY_CHUNK][hit] = kinds[f]
        normal[lo : lo + RAY_CHUNK][hit] = nrm
    return t, kind, normal


def face_hits(mesh: trimesh.Trimesh, origins: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """Index of the first face hit per ray (N,), -1 for misses."""
    intersector = trimesh.ray.ray_pyembree.RayMeshIntersector(mesh) if trimesh.ray.has_embree else mesh.ray
    out = np.full(len(origins), -1, np.int64)
    for lo in range(0, len(origins), RAY_CHUNK):
        o = origins[lo : lo + RAY_CHUNK]
        out[lo : lo + RAY_CHUNK] = intersector.intersects_first(o, np.broadcast_to(direction, o.shape))
    return out
