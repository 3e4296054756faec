"""2-D helpers on the ground plane: convex hull and the minimum-area rectangle."""
from __future__ import annotations

import math

import numpy as np


def convex_hull(points: np.ndarray) -> np.ndarray:
    """Convex hull (K, 2), counter-clockwise in the given coordinates; monotone chain on
    plain floats (it runs thousands of times per box fit on eight points)."""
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
    """Smallest enclosing rectangle of 2-D points (rotating calipers over hull edges):
    (center (x, z), angle_rad of the first axis from +x toward +z, length along it,
    width across it)."""
    hull = convex_hull(points)
    if len(hull) < 3:
        p = np.asarray(points, dtype=np.float64)
        c = p.mean(axis=0)
        return (float(c[0]), float(c[1])), 0.0, float(np.ptp(p[:, 0])), float(np.ptp(p[:, 1]))
    best = None
    edges = np.roll(hull, -1, axis=0) - hull
    for ex, ez in edges:
        ang = math.atan2(ez, ex)
        ax = np.array([math.cos(ang), math.sin(ang)])
        perp = np.array([-ax[1], ax[0]])
        a, b = hull @ ax, hull @ perp
        area = np.ptp(a) * np.ptp(b)
        if best is None or area < best[0] - 1e-9:
            best = (area, ang, a.min(), a.max(), b.min(), b.max(), ax, perp)
    _, ang, a0, a1, b0, b1, ax, perp = best
    c = ax * (a0 + a1) / 2 + perp * (b0 + b1) / 2
    return (float(c[0]), float(c[1])), float(ang), float(a1 - a0), float(b1 - b0)
