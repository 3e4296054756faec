"""2-D helpers on the ground plane: the minimum-area rectangle (trimesh's oriented
bounds) and the convex hull the compiled box fit follows."""
from __future__ import annotations

import math

import numpy as np


def convex_hull(points: np.ndarray) -> np.ndarray:
    """Convex hull of 2-D points by Andrew's monotone chain: the reference objects/footprint's
    compiled hull follows step for step (same vertices, same order).

    Parameters
    ----------
    points : (N, 2) array_like of float
        Points, e.g. (x, z) in meters.

    Returns
    -------
    (K, 2) float64
        Counter-clockwise (in the points' own axes), starting at the lowest (first
        coordinate, then second) point; collinear and repeated points dropped.
    """
    pts = sorted(map(tuple, np.asarray(points, dtype=np.float64).tolist()))

    def half(seq):
        out: list[tuple[float, float]] = []
        for p in seq:
            while len(out) >= 2 and ((out[-1][0] - out[-2][0]) * (p[1] - out[-2][1])
                                     - (out[-1][1] - out[-2][1]) * (p[0] - out[-2][0])) <= 0:
                out.pop()
            out.append(p)
        return out

    lower, upper = half(pts), half(pts[::-1])
    return np.array(lower[:-1] + upper[:-1])


def min_area_rect(points: np.ndarray) -> tuple[tuple[float, float], float, float, float]:
    """The smallest rectangle enclosing 2-D points (trimesh.bounds.oriented_bounds_2D).

    Parameters
    ----------
    points : (N, 2) float
        Points (x, z) in meters.

    Returns
    -------
    center : (x, z) meters
    angle_rad : float
        Direction of the rectangle's first axis, from +x toward +z: that of the
        first edge of the convex hull (counter-clockwise from its lowest point) the
        rectangle is flush with.
    length, width : float
        Extents along the first axis and across it, meters.

    Fewer than three points not on one line give the axis-aligned box of the
    points about their mean, angle 0.
    """
    import trimesh
    from scipy.spatial import QhullError

    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    hull = convex_hull(p)
    try:
        if len(hull) < 3:
            raise QhullError("degenerate")
        transform, extents = trimesh.bounds.oriented_bounds_2D(p)
    except QhullError:
        c = p.mean(axis=0)
        return (float(c[0]), float(c[1])), 0.0, float(np.ptp(p[:, 0])), float(np.ptp(p[:, 1]))
    rot, shift = transform[:2, :2], transform[:2, 2]
    center = -rot.T @ shift  # the rectangle's center maps to the origin
    edges = np.roll(hull, -1, axis=0) - hull
    directions = edges / np.linalg.norm(edges, axis=1, keepdims=True)
    # The first hull edge along either axis of the rectangle names its first axis.
    along = np.abs(directions @ rot[1])  # |sin| of the angle to the rectangle's x axis
    across = np.abs(directions @ rot[0])
    k = int(np.argmax(np.minimum(along, across) < 1e-9)) if (np.minimum(along, across) < 1e-9).any() \
        else int(np.argmin(np.minimum(along, across)))
    length, width = (float(extents[0]), float(extents[1])) if along[k] <= across[k] else (float(extents[1]), float(extents[0]))
    angle = math.atan2(directions[k, 1], directions[k, 0])
    return (float(center[0]), float(center[1])), angle, length, width
