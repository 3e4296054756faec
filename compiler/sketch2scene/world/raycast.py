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
    """The first face each of a set of parallel rays hits.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        The triangles, meters.
    origins : (N, 3) float64
        The rays' starts, meters, the mesh's frame.
    direction : (3,) float64
        The one direction of every ray.

    Returns
    -------
    (N,) int64
        Index into mesh.faces, -1 for a miss.
    """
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
    """Rays from origins along one direction against (mesh, kind) pairs.

    Parameters
    ----------
    meshes : list of (trimesh.Trimesh, int)
        Each mesh (meters) with the kind its hits report.
    origins : (N, 3) float64
        The rays' starts, meters.
    direction : (3,) float64
        The one direction of every ray; t is measured in units of its length.

    Returns
    -------
    t : (N,) float64
        Distance to the hit face's plane in units of |direction| (meters for a unit
        direction), NaN for a miss.
    kind : (N,) int64
        The kind of the mesh hit, 0 for a miss.
    normal : (N, 3) float64
        The hit face's unit normal (zeros for a miss).
    """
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
