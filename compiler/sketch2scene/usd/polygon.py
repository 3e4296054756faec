"""Ear-clipping triangulation of simple polygons (water outlines)."""
from __future__ import annotations

import numpy as np


def triangulate(points_xz: np.ndarray) -> np.ndarray:
    """Triangles (T, 3) of a simple polygon given as [x, z] points (either
    orientation), wound so that in the Unity frame cross(b - a, c - a) points up
    (+Y): clockwise in (x, z). Degenerate input stops early rather than looping."""
    pts = np.asarray(points_xz, dtype=np.float64)
    n = len(pts)
    if n < 3:
        return np.empty((0, 3), np.int64)
    area = float(np.dot(pts[:, 0], np.roll(pts[:, 1], -1)) - np.dot(pts[:, 1], np.roll(pts[:, 0], -1)))
    order = list(range(n)) if area > 0 else list(range(n - 1, -1, -1))  # counter-clockwise in (x, z)

    def cross(a, b, c) -> float:
        return (pts[b, 0] - pts[a, 0]) * (pts[c, 1] - pts[a, 1]) - (pts[b, 1] - pts[a, 1]) * (pts[c, 0] - pts[a, 0])

    tris = []
    guard = 0
    while len(order) > 3 and guard < n * n:
        guard += 1
        m = len(order)
        for i in range(m):
            a, b, c = order[i - 1], order[i], order[(i + 1) % m]
            if cross(a, b, c) <= 0:
                continue
            if any(p not in (a, b, c) and cross(a, b, p) >= 0 and cross(b, c, p) >= 0 and cross(c, a, p) >= 0 for p in order):
                continue
            tris.append((a, c, b))  # clockwise in (x, z)
            order.pop(i)
            break
        else:
            break
    if len(order) == 3:
        tris.append((order[0], order[2], order[1]))
    return np.array(tris, dtype=np.int64).reshape(-1, 3)
