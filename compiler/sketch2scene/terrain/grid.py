"""The bird's-eye grid of the terrain: vertex positions of an R x R heightmap."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..defaults import HEIGHTMAP_RESOLUTION_MAX, HEIGHTMAP_RESOLUTION_MIN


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
        """World x and z of every vertex.

        Returns
        -------
        xs, zs : (R, R) float64
            Meters, Unity frame; read-only broadcast views, row 0 = south, column 0 = west.
        """
        r = self.resolution
        xs = self.x0_m + np.arange(r) / (r - 1) * self.size_x_m
        zs = self.z0_m + np.arange(r) / (r - 1) * self.size_z_m
        return np.broadcast_to(xs[None, :], (r, r)), np.broadcast_to(zs[:, None], (r, r))

    def to_world(self, rows: np.ndarray, cols: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Continuous grid coordinates -> world x, z.

        Parameters
        ----------
        rows, cols : array_like of float
            Row (0 = south) and column (0 = west) coordinates, 0 .. R - 1 on the grid.

        Returns
        -------
        x, z : ndarray of float64
            Meters, Unity frame, the broadcast shape.
        """
        r = self.resolution - 1
        return self.x0_m + np.asarray(cols) / r * self.size_x_m, self.z0_m + np.asarray(rows) / r * self.size_z_m

    def to_grid(self, x_m: np.ndarray, z_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World x, z -> continuous grid coordinates (to_world's inverse).

        Parameters
        ----------
        x_m, z_m : array_like of float
            Meters, Unity frame.

        Returns
        -------
        rows, cols : ndarray of float64
            0 .. R - 1 on the grid (outside it beyond), row 0 = south.
        """
        r = self.resolution - 1
        return (np.asarray(z_m) - self.z0_m) / self.size_z_m * r, (np.asarray(x_m) - self.x0_m) / self.size_x_m * r


def resolution_for(size_m: float, ground_sample_m: float, lo: int = HEIGHTMAP_RESOLUTION_MIN,
                   hi: int = HEIGHTMAP_RESOLUTION_MAX) -> int:
    """Smallest 2^n + 1 whose spacing does not exceed the image's ground sampling."""
    r = lo
    while r < hi and size_m / (r - 1) > ground_sample_m:
        r = (r - 1) * 2 + 1
    return r
