"""Triangulation of simple polygons (water outlines), by mapbox's earcut (C++)."""
from __future__ import annotations

import numpy as np


def triangulate(points_xz: np.ndarray) -> np.ndarray:
    """Triangles (T, 3) of a simple polygon given as [x, z] points (N, 2), either
    orientation, wound so that in the Unity frame cross(b - a, c - a) points up
    (+Y): clockwise in (x, z). Fewer than 3 points or a degenerate outline give
    no triangles."""
    import mapbox_earcut

    pts = np.ascontiguousarray(points_xz, dtype=np.float64).reshape(-1, 2)
    if len(pts) < 3:
        return np.empty((0, 3), np.int64)
    tris = mapbox_earcut.triangulate_float64(pts, np.array([len(pts)], dtype=np.uint32)).astype(np.int64).reshape(-1, 3)
    a, b, c = pts[tris[:, 0]], pts[tris[:, 1]], pts[tris[:, 2]]
    ccw = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]) > 0
    tris[ccw] = tris[ccw][:, [0, 2, 1]]
    return tris
