"""First hits of parallel rays on triangle meshes, for the world renderer.

The world's own ray caster (trimesh's Embree intersector when embreex is
installed, trimesh's pure-numpy one otherwise), so the ground truth shares no code
with the compiler it checks.
"""
from __future__ import annotations

import numpy as np
import trimesh

RAY_CHUNK = 1 << 20  # rays per call: bounds the temporaries' memory


def first_faces(mesh: trimesh.Trimesh, origins: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """Index of the first face each ray hits, (N,) int64, -1 for a miss.

    origins: (N, 3) metres; direction: (3,), the same for every ray."""
    if trimesh.ray.has_embree:
        intersector = trimesh.ray.ray_pyembree.RayMeshIntersector(mesh)
    else:
        intersector = trimesh.ray.ray_triangle.RayMeshIntersector(mesh)
    faces = np.full(len(origins), -1, np.int64)
    for lo in range(0, len(origins), RAY_CHUNK):
        chunk = origins[lo : lo + RAY_CHUNK]
        faces[lo : lo + RAY_CHUNK] = intersector.intersects_first(chunk, np.broadcast_to(direction, chunk.shape))
    return faces


def _concatenate(meshes: list[trimesh.Trimesh]) -> trimesh.Trimesh:
    """One mesh of many, vertices and faces in order (trimesh.util.concatenate's
    result, without its per-mesh caches: thousands of trees cost their arrays only)."""
    offsets = np.cumsum([0] + [len(m.vertices) for m in meshes[:-1]])
    vertices = np.concatenate([np.asarray(m.vertices, dtype=np.float64) for m in meshes])
    faces = np.concatenate([np.asarray(m.faces, dtype=np.int64) + o for m, o in zip(meshes, offsets)])
    return trimesh.Trimesh(vertices, faces, process=False)


def cast(meshes: list[tuple[trimesh.Trimesh, int]], origins: np.ndarray, direction: np.ndarray
         ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rays from origins (N, 3) along one direction (3,) against (mesh, kind) pairs.

    Returns the distance t (N,) in units of |direction| (NaN for a miss), the kind of
    the mesh hit (N,) int64 (0 for a miss) and the hit face's unit normal (N, 3)."""
    mesh = _concatenate([m for m, _ in meshes])
    face_kind = np.concatenate([np.full(len(m.faces), k) for m, k in meshes])
    faces = first_faces(mesh, origins, direction)
    t = np.full(len(origins), np.nan)
    kind = np.zeros(len(origins), np.int64)
    normal = np.zeros((len(origins), 3))
    vertex0, face_normals = mesh.triangles[:, 0], mesh.face_normals
    for lo in range(0, len(origins), RAY_CHUNK):
        sl = slice(lo, lo + RAY_CHUNK)
        hit = faces[sl] >= 0
        f = faces[sl][hit]
        n = face_normals[f]
        # Distance to the hit triangle's plane, exact (Embree's own t is float32).
        t[sl][hit] = np.einsum("ij,ij->i", n, vertex0[f] - origins[sl][hit]) / (n @ direction)
        kind[sl][hit] = face_kind[f]
        normal[sl][hit] = n
    return t, kind, normal
