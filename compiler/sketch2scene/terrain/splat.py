"""Splatmaps and texture layers from the bird's-eye terrain labels."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from ..bundle.codecs import quantize_weights
from ..bundle.model import TerrainLayer
from ..defaults import CLASS_TO_CATEGORY, LAYER_METALLIC, TerrainOptions
from ..textures.catalog import TextureTile, pick_tile
from .grid import TerrainGrid


@dataclass
class SplatResult:
    splat: np.ndarray  # uint8 (A, A, L), row 0 = south
    layers: list[TerrainLayer]
    blobs: dict[str, bytes]  # texture files by bundle path
    layer_of_class: dict[str, int]
    chosen_tiles: dict[str, str]  # layer name -> tile id


def texel_centers(grid: TerrainGrid, a: int) -> tuple[np.ndarray, np.ndarray]:
    """Continuous grid (row, col) coordinates of the A x A texel centers."""
    c = (np.arange(a) + 0.5) / a * (grid.resolution - 1)
    return np.broadcast_to(c[:, None], (a, a)), np.broadcast_to(c[None, :], (a, a))


def build_splat(class_idx: np.ndarray, colors: np.ndarray, classes: list[str], grid: TerrainGrid, a: int,
                tiles: list[TextureTile], opts: TerrainOptions) -> SplatResult:
    """class_idx: int (R, R) class index per vertex; colors: float (R, R, 3) sRGB 0..1
    basemap color seen at each vertex. One layer per texture category present."""
    present = [k for k in range(len(classes)) if (class_idx == k).any()]
    categories: list[str] = []
    for k in present:
        cat = CLASS_TO_CATEGORY[classes[k]]
        if cat not in categories:
            categories.append(cat)
    sigma = max(opts.splat_blend_m / grid.cell_m, 0.0)
    rows, cols = texel_centers(grid, a)
    weights = np.empty((a, a, len(categories)), dtype=np.float64)
    layers, blobs, chosen, layer_of_class = [], {}, {}, {}
    for li, cat in enumerate(categories):
        members = [k for k in present if CLASS_TO_CATEGORY[classes[k]] == cat]
        for k in members:
            layer_of_class[classes[k]] = li
        onehot = np.isin(class_idx, members).astype(np.float64)
        if sigma > 0:
            onehot = ndimage.gaussian_filter(onehot, sigma, mode="nearest")
        weights[:, :, li] = ndimage.map_coordinates(onehot, [rows, cols], order=1, mode="nearest")
        sel = np.isin(class_idx, members)
        target = tuple(float(v) for v in colors[sel].mean(axis=0)) if sel.any() else None
        tile = pick_tile(tiles, cat, target)
        albedo_png, normal_png = tile.load()
        name = f"{li}_{cat}"
        albedo_path = f"textures/{name}_albedo.png"
        blobs[albedo_path] = albedo_png
        normal_path = None
        if normal_png is not None:
            normal_path = f"textures/{name}_normal.png"
            blobs[normal_path] = normal_png
        chosen[name] = tile.id
        layers.append(TerrainLayer(name=name, category=cat, albedo=albedo_path, normal=normal_path,
                                   tile_size_m=(tile.tile_size_m, tile.tile_size_m), metallic=LAYER_METALLIC,
                                   smoothness=tile.smoothness, mean_color_srgb=tile.mean_color_srgb))
    return SplatResult(quantize_weights(weights), layers, blobs, layer_of_class, chosen)
