"""The orthographic isometric camera of scene format v1 (Unity frame).

azimuth a, elevation e below the horizon:
  forward f = (sin a cos e, -sin e, cos a cos e)
  right   r = (cos a, 0, -sin a)
  up      u = (sin a sin e, cos e, cos a sin e)
Pixel (column i, row j, rows downwards) of a W x H image at depth d (meters along f)
is P = center + ((i + 0.5) - W/2) s r + (H/2 - (j + 0.5)) s u + d f.

Because r is horizontal and the horizontal parts of f and u are both parallel to
h = (sin a, 0, cos a), each image column sees one vertical slice of the world: the
plane at offset q along r. Terrain reconstruction uses this (see terrain.heightfield).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np


@dataclass(frozen=True)
class OrthoCamera:
    """An orthographic camera over the ground, Unity frame (meters, +Y up).

    azimuth_rad: the view's heading about +Y, from +z toward +x; elevation_rad: how
    far it looks down; pixel_size_m: meters per pixel across the view; center_m:
    the point on the image center's ray at depth 0 (depths run along `forward`
    from the image plane through it); width_px, height_px: the image."""

    azimuth_rad: float
    elevation_rad: float
    pixel_size_m: float
    center_m: tuple[float, float, float]
    width_px: int
    height_px: int

    @cached_property
    def forward(self) -> np.ndarray:
        """f, the viewing direction.

        Returns
        -------
        (3,) float64
            Unit vector, Unity frame: (sin a cos e, -sin e, cos a cos e).
        """
        a, e = self.azimuth_rad, self.elevation_rad
        return np.array([np.sin(a) * np.cos(e), -np.sin(e), np.cos(a) * np.cos(e)])

    @cached_property
    def right(self) -> np.ndarray:
        """r, horizontal: the image's +column direction.

        Returns
        -------
        (3,) float64
            Unit vector, Unity frame: (cos a, 0, -sin a).
        """
        a = self.azimuth_rad
        return np.array([np.cos(a), 0.0, -np.sin(a)])

    @cached_property
    def up(self) -> np.ndarray:
        """u: the image's up (-row) direction.

        Returns
        -------
        (3,) float64
            Unit vector, Unity frame: (sin a sin e, cos e, cos a sin e).
        """
        a, e = self.azimuth_rad, self.elevation_rad
        return np.array([np.sin(a) * np.sin(e), np.cos(e), np.cos(a) * np.sin(e)])

    @cached_property
    def horizontal(self) -> np.ndarray:
        """h: the horizontal viewing direction.

        Returns
        -------
        (3,) float64
            Unit vector, Unity frame: (sin a, 0, cos a).
        """
        a = self.azimuth_rad
        return np.array([np.sin(a), 0.0, np.cos(a)])

    def image_offsets_m(self, cols: np.ndarray, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Offsets of pixel centers from the image center on the image plane.

        Parameters
        ----------
        cols, rows : array_like of float
            Pixel indices (column, row; rows run down), shapes that broadcast.

        Returns
        -------
        x, y : ndarray of float64
            Meters along r and along u.
        """
        s = self.pixel_size_m
        return ((np.asarray(cols) + 0.5) - self.width_px / 2) * s, (self.height_px / 2 - (np.asarray(rows) + 0.5)) * s

    def unproject(self, cols: np.ndarray, rows: np.ndarray, depth_m: np.ndarray) -> np.ndarray:
        """World points of pixels at depths along f.

        Parameters
        ----------
        cols, rows : array_like of float
            Pixel indices (integer values are pixel centers), one shape (...).
        depth_m : array_like of float
            Depth along f from the image plane through center_m, meters, the same shape.

        Returns
        -------
        (..., 3) float64
            Points in meters, Unity frame.
        """
        x, y = self.image_offsets_m(cols, rows)
        d = np.asarray(depth_m, dtype=np.float64)
        return (np.asarray(self.center_m) + x[..., None] * self.right + y[..., None] * self.up + d[..., None] * self.forward)

    def project(self, points_m: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Image coordinates and depth of world points; the inverse of `unproject`.

        Parameters
        ----------
        points_m : (..., 3) array_like of float
            Points in meters, Unity frame.

        Returns
        -------
        cols, rows : (...) float64
            Continuous pixel indices whose integer values are pixel centers (rows run down).
        depth : (...) float64
            Meters along f from the image plane through center_m.
        """
        p = np.asarray(points_m, dtype=np.float64) - np.asarray(self.center_m)
        s = self.pixel_size_m
        cols = p @ self.right / s + self.width_px / 2 - 0.5
        rows = self.height_px / 2 - 0.5 - p @ self.up / s
        return cols, rows, p @ self.forward

    def slice_coords(self, x_m: np.ndarray, z_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """For ground positions: the image column whose vertical slice holds each, and the distance along h.

        Parameters
        ----------
        x_m, z_m : array_like of float
            World x and z, meters, Unity frame, shapes that broadcast.

        Returns
        -------
        cols : ndarray of float64
            Continuous image column (integer values are pixel centers).
        t : ndarray of float64
            Distance along h from the camera's center, meters.
        """
        dx, dz = np.asarray(x_m) - self.center_m[0], np.asarray(z_m) - self.center_m[2]
        a = self.azimuth_rad
        q = dx * np.cos(a) - dz * np.sin(a)
        t = dx * np.sin(a) + dz * np.cos(a)
        return q / self.pixel_size_m + self.width_px / 2 - 0.5, t

    @property
    def level_ground_spacing_m(self) -> float:
        """Distance along h between the ground points of two vertically adjacent
        pixels on level ground: s / sin(e)."""
        return self.pixel_size_m / np.sin(self.elevation_rad)
