"""Roads: the terrain flattened across the road width along road regions."""
from __future__ import annotations

import numpy as np

from ..defaults import ROAD_MIN_SIGMA_CELLS, TerrainOptions
from .filters import distance_cells, smooth_at
from .grid import TerrainGrid


def flatten_roads(heights_m: np.ndarray, road: np.ndarray, grid: TerrainGrid, opts: TerrainOptions) -> np.ndarray:
    """Heights with road vertices replaced by a road-only smoothed surface.

    The smoothing is a normalized Gaussian over road vertices only (sigma = half the
    flatten width), so the cross slope vanishes while the road still follows the land
    lengthwise; a feather of road_edge_blend_m joins it to the verges.

    Parameters
    ----------
    heights_m : (R, R) float64
        Heights in meters, row 0 = south.
    road : (R, R) bool
        Road vertices.
    grid : TerrainGrid
        Its cell_m converts the options' meters to cells.
    opts : TerrainOptions
        road_flatten_width_m and road_edge_blend_m.

    Returns
    -------
    (R, R) float64
        Heights in meters; heights_m itself when there is no road.
    """
    if not road.any():
        return heights_m
    cell = grid.cell_m
    sigma = max(opts.road_flatten_width_m / 2.0 / cell, ROAD_MIN_SIGMA_CELLS)
    w = road.astype(np.float32)
    inside = distance_cells(~road) * cell  # 0 on the road, grows outside
    feather_m = max(opts.road_edge_blend_m, 1e-6)
    # Only the road and its feather change (a few percent of a terrain): the smoothed
    # surface and the blend are evaluated there only, element by element as on the
    # whole grid, so the same bytes.
    at = np.flatnonzero(inside.ravel() < feather_m)
    rows, cols = np.divmod(at, heights_m.shape[1])
    num_at, den_at = smooth_at(heights_m * w, sigma, rows, cols), smooth_at(w, sigma, rows, cols)
    h_at = heights_m.ravel()[at]
    flat = np.where(den_at > 1e-6, num_at / np.maximum(den_at, 1e-6), h_at)
    blend = np.clip(1.0 - inside.ravel()[at] / feather_m, 0.0, 1.0)
    blend = blend * blend * (3 - 2 * blend)
    out = np.array(heights_m, copy=True)
    out.ravel()[at] = h_at * (1 - blend) + flat * blend
    return out
