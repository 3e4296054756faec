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
    face = face_hits(mesh, origins, direction)
    t = np.full(len(origins), np.nan)
    kind = np.zeros(len(origins), np.int64)
    normal = np.zeros((len(origins), 3))
    tri0, fn = mesh.triangles[:, 0], mesh.face_normals
    for lo in range(0, len(origins), RAY_CHUNK):  # chunks bound the temporaries' memory
        sl = slice(lo, lo + RAY_CHUNK)
        hit = face[sl] >= 0
        f = face[sl][hit]
        nrm = fn[f]
        # Exact ray-plane distance of the hit triangle.
        t[sl][hit] = np.einsum("ij,ij->i", nrm, tri0[f] - origins[sl][hit]) / (nrm @ direction)
        kind[sl][hit] = kinds[f]
        normal[sl][hit] = nrm
    return t, kind, normal


def face_hits(mesh: trimesh.Trimesh, origins: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """Index of the first face hit per ray (N,), -1 for misses."""
    intersector = trimesh.ray.ray_pyembree.RayMeshIntersector(mesh) if trimesh.ray.has_embree else mesh.ray
    out = np.full(len(origins), -1, np.int64)
    for lo in range(0, len(origins), RAY_CHUNK):
        o = origins[lo : lo + RAY_CHUNK]
        out[lo : lo + RAY_CHUNK] = intersector.intersects_first(o, np.broadcast_to(direction, o.shape))
    return out
