"""First hits of parallel rays on triangle meshes (trimesh + Embree when present)."""
from __future__ import annotations

import numpy as np
import trimesh

RAY_CHUNK = 1 << 20


def cast(meshes: list[tuple[trimesh.Trimesh, int]], origins: np.ndarray, direction: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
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
        Distance to the hit face's plane in units of |direction|, NaN for a miss.
    kind : (N,) int64
        The kind of the mesh hit, 0 for a miss.
    normal : (N, 3) float64
        The hit face's unit normal (zeros for a miss).
    """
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
