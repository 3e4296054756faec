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
        """Vertex spacing, meters (the larger side's when the terrain is not square)."""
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

    def to_grid(self, x_m: np.ndarray, z_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World x, z (meters) -> continuous (row, col) grid coordinates (to_world's inverse)."""
        r = self.resolution - 1
        return (np.asarray(z_m) - self.z0_m) / self.size_z_m * r, (np.asarray(x_m) - self.x0_m) / self.size_x_m * r


def resolution_for(size_m: float, ground_sample_m: float, lo: int = 33, hi: int = 4097) -> int:
    """Smallest 2^n + 1 whose spacing does not exceed the image's ground sampling."""
    r = lo
    while r < hi and size_m / (r - 1) > ground_sample_m:
        r = (r - 1) * 2 + 1
    return r
