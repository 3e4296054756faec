"""The bird's-eye grid of the terrain: vertex positions of an R x R heightmap."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class TerrainGrid:
    """R x R vertices over [x0, x0 + size_x] x [z0, z0 + size_z]; row 0 = south."""

    x0_m: float
    z0_m: float
    size_x_m: float
    size_z_m: float
    resolution: int

    @property
    def cell_m(self) -> float:
        return max(self.size_x_m, self.size_z_m) / (self.resolution - 1)

    def vertex_xz(self) -> tuple[np.ndarray, np.ndarray]:
        """x, z (R, R) of every vertex."""
        r = self.resolution
        xs = self.x0_m + np.arange(r) / (r - 1) * self.size_x_m
        zs = self.z0_m + np.arange(r) / (r - 1) * self.size_z_m
        return np.broadcast_to(xs[None, :], (r, r)), np.broadcast_to(zs[:, None], (r, r))

    def to_world(self, rows: np.ndarray, cols: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Continuous (row, col) grid coordinates -> world x, z."""
        r = self.resolution - 1
        return self.x0_m + np.asarray(cols) / r * self.size_x_m, self.z0_m + np.asarray(rows) / r * self.size_z_m


def resolution_for(size_m: float, ground_sample_m: float, lo: int = 33, hi: int = 4097) -> int:
    """Smallest 2^n + 1 whose spacing does not exceed the image's ground sampling."""
    r = lo
    while r < hi and size_m / (r - 1) > ground_sample_m:
        r = (r - 1) * 2 + 1
    return r


def terrain_normals(heights_m: np.ndarray, dx_m: float, dz_m: float, dtype=np.float64) -> np.ndarray:
    """Unit normals (R, C, 3) of a heightfield (R, C; both >= 2), Unity frame (rows = z,
    columns = x), in float64 or float32 (the float64 result rounded once).

    np.gradient's differences (central inside, one-sided on the edges) and the
    vector (-gx, 1, -gz) over np.linalg.norm, by the same operations in the same
    order (same bits), without their stacked temporaries (~7x faster)."""
    h = np.asarray(heights_m, dtype=np.float64)
    out = np.empty((*h.shape, 3), dtype=dtype)
    gx, gz = np.empty_like(h), np.empty_like(h)
    gz[1:-1] = (h[2:] - h[:-2]) / (2.0 * dz_m)
    gz[0], gz[-1] = (h[1] - h[0]) / dz_m, (h[-1] - h[-2]) / dz_m
    gx[:, 1:-1] = (h[:, 2:] - h[:, :-2]) / (2.0 * dx_m)
    gx[:, 0], gx[:, -1] = (h[:, 1] - h[:, 0]) / dx_m, (h[:, -1] - h[:, -2]) / dx_m
    norm = gx * gx
    norm += 1.0
    norm += gz * gz
    np.sqrt(norm, out=norm)
    out[..., 0] = -gx / norm
    out[..., 1] = 1.0 / norm
    out[..., 2] = -gz / norm
    return out
