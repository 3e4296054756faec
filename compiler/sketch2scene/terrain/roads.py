"""Roads: the terrain flattened across the road width along road regions."""
from __future__ import annotations

import numpy as np

from ..defaults import TerrainOptions
from .filters import distance_cells, smooth
from .grid import TerrainGrid


def flatten_roads(heights_m: np.ndarray, road: np.ndarray, grid: TerrainGrid, opts: TerrainOptions) -> np.ndarray:
    """Heights (R, R) with road vertices replaced by a road-only smoothed surface.

    The smoothing is a normalized Gaussian over road vertices only (sigma = half the
    flatten width), so the cross slope vanishes while the road still follows the
    land lengthwise; a feather of road_edge_blend_m joins it to the verges."""
    if not road.any():
        return heights_m
    cell = grid.cell_m
    sigma = max(opts.road_flatten_width_m / 2.0 / cell, 0.5)
    w = road.astype(np.float32)
    num = smooth(heights_m * w, sigma)
    den = smooth(w, sigma)
    flat = np.where(den > 1e-6, num / np.maximum(den, 1e-6), heights_m)
    inside = distance_cells(~road) * cell  # 0 on the road, grows outside
    blend = np.clip(1.0 - inside / max(opts.road_edge_blend_m, 1e-6), 0.0, 1.0)
    blend = blend * blend * (3 - 2 * blend)
    return heights_m * (1 - blend) + flat * blend
