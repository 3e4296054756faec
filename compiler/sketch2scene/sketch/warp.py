"""Sketch -> ground layout: per-category masks on the world grid.

`iso` (the paper's view): the sketch is a picture taken with the orthographic camera
of scene format v1. The terrain is the square that holds the whole picture's ground
footprint, so no stroke is lost; ground outside the picture is blank (free for
invented content). Each ground cell takes the sketch pixel it projects to, with its
height when one is known (the builder warps twice: flat, then over its relief).
`top`: the sketch is a map, north up, padded to a square.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..defaults import SketchOptions
from ..geometry.camera import OrthoCamera
from .files import Sketch


@dataclass
class GroundLayout:
    """A sketch laid on the world grid: per category a bool (G, G) mask of the cells
    it covers, which cells the sketch sees at all, the grid's origin and side
    (meters) and, for an iso sketch, the camera it was drawn with."""

    categories: list[str]
    masks: np.ndarray  # bool (C, G, G), row 0 = south, column 0 = west
    seen: np.ndarray  # bool (G, G): ground the sketch covers
    x0_m: float
    z0_m: float
    size_m: float
    view: str
    camera: OrthoCamera | None  # the sketch's camera (iso view)

    @property
    def resolution(self) -> int:
        """G, grid vertices a side."""
        return self.masks.shape[1]

    @property
    def cell_m(self) -> float:
        """Grid spacing, meters."""
        return self.size_m / (self.resolution - 1)

    def mask(self, category: str) -> np.ndarray:
        """One category's cells.

        Parameters
        ----------
        category : str
            A category name; one the sketch lacks gives all False.

        Returns
        -------
        (G, G) bool
            Row 0 = south, column 0 = west; a view into `masks` for a known category.
        """
        if category not in self.categories:
            return np.zeros(self.masks.shape[1:], bool)
        return self.masks[self.categories.index(category)]

    def cell_centers(self) -> tuple[np.ndarray, np.ndarray]:
        """World x and z of the grid samples.

        Returns
        -------
        xx, zz : (G, G) float64
            Meters, Unity frame (x east, z north): xx[i, j] = x0_m + j * cell_m,
            zz[i, j] = z0_m + i * cell_m (row 0 = south).
        """
        u = np.arange(self.resolution) * self.cell_m
        zz, xx = np.meshgrid(self.z0_m + u, self.x0_m + u, indexing="ij")
        return xx, zz


def sketch_camera(sketch_hw: tuple[int, int], opts: SketchOptions) -> OrthoCamera:
    """The iso camera whose picture's ground footprint (at y = 0) fits inside the terrain
    square of side opts.terrain_size_m, centered on the terrain."""
    h, w = sketch_hw
    a, e = math.radians(opts.azimuth_deg), math.radians(opts.elevation_deg)
    # Footprint half-extents: w s / 2 along r, h s / (2 sin e) along the horizontal view.
    per_s = max(w * abs(math.cos(a)) + h * abs(math.sin(a)) / math.sin(e),
                w * abs(math.sin(a)) + h * abs(math.cos(a)) / math.sin(e))
    # The footprint fills less than the square: raised ground is seen nearer the
    # camera, and the picture's corners must still show terrain.
    s = opts.iso_footprint_share * opts.terrain_size_m / per_s
    return OrthoCamera(a, e, s, (0.0, 0.0, 0.0), w, h)


def warp_to_ground(sketch: Sketch, opts: SketchOptions, heights_m: np.ndarray | None = None,
                   water_level_m: float | None = None) -> GroundLayout:
    """The sketch laid on the world grid.

    Parameters
    ----------
    sketch : Sketch
        bool masks (C, H, W), row 0 = the picture's top.
    opts : SketchOptions
        view ("top": a north-up map padded to a square; "iso": the picture of
        sketch_camera), terrain_size_m, grid_resolution G.
    heights_m : ndarray, float (G, G), optional
        The ground the iso sketch shows, meters, row 0 = south; None: flat at y = 0.
    water_level_m : float, optional
        Iso: ground below it is seen at the water's surface (a picture shows water,
        not its bed) and water strokes are sampled at that level, so top and iso agree.

    Returns
    -------
    GroundLayout
        bool (C, G, G) masks and the cells seen, on a grid centered on the origin.
    """
    g, size = opts.grid_resolution, opts.terrain_size_m
    x0 = z0 = -size / 2
    h_px, w_px = sketch.shape
    if opts.view == "top":
        side = max(h_px, w_px)
        pad_r, pad_c = (side - h_px) // 2, (side - w_px) // 2
        idx = np.minimum(((np.arange(g) + 0.5) * side / g).astype(int), side - 1)
        rows = (side - 1 - idx)[:, None] - pad_r  # grid row 0 = south = bottom of the map
        cols = idx[None, :] - pad_c
        rows, cols = np.broadcast_to(rows, (g, g)), np.broadcast_to(cols, (g, g))
        camera = None
    else:
        camera = sketch_camera(sketch.shape, opts)
        u = x0 + np.arange(g) * size / (g - 1)
        zz, xx = np.meshgrid(u, u, indexing="ij")
        yy = np.zeros_like(xx) if heights_m is None else np.asarray(heights_m, np.float64)
        if water_level_m is not None:
            yy = np.maximum(yy, water_level_m)
        c, r, _ = camera.project(np.stack([xx, yy, zz], axis=-1))
        rows, cols = np.rint(r).astype(np.int64), np.rint(c).astype(np.int64)
    seen = (rows >= 0) & (rows < h_px) & (cols >= 0) & (cols < w_px)
    masks = np.zeros((len(sketch.categories), g, g), bool)
    masks[:, seen] = sketch.masks[:, rows[seen], cols[seen]]
    if camera is not None and water_level_m is not None:
        # Water is flat at its level whatever the relief around it: sampled there, the
        # cells a water stroke covers are the ones that show it once they are water.
        from .legend import ROLE_WATER, category_role

        c, r, _ = camera.project(np.stack([xx, np.full_like(xx, water_level_m), zz], axis=-1))
        rw, cw = np.rint(r).astype(np.int64), np.rint(c).astype(np.int64)
        ok = (rw >= 0) & (rw < h_px) & (cw >= 0) & (cw < w_px)
        for k, cat in enumerate(sketch.categories):
            if category_role(cat) == ROLE_WATER:
                masks[k] = False
                masks[k, ok] = sketch.masks[k, rw[ok], cw[ok]]
    return GroundLayout(list(sketch.categories), masks, seen, x0, z0, size, opts.view, camera)
