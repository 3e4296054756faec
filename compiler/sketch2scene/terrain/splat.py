"""Splatmaps and texture layers from the bird's-eye terrain labels."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from ..bundle.codecs import quantize_weights
from ..bundle.model import TerrainLayer
from ..defaults import CLASS_TO_CATEGORY, LAYER_METALLIC, TerrainOptions
from ..textures.catalog import TextureTile, pick_tile
from .filters import smooth
from .grid import TerrainGrid


@dataclass
class SplatResult:
    splat: np.ndarray  # uint8 (A, A, L), row 0 = south
    layers: list[TerrainLayer]
    blobs: dict[str, bytes]  # texture files by bundle path
    layer_of_class: dict[str, int]
    chosen_tiles: dict[str, str]  # layer name -> tile id


def resample_to_texels(values: np.ndarray, grid: TerrainGrid, a: int) -> np.ndarray:
    """Bilinear values (A, A) at the texel centers of a vertex field (R, R).

    With A = R - 1 (the default) each texel center is the middle of a grid cell, so
    bilinear interpolation is the mean of its four corners."""
    if a == grid.resolution - 1:
        return 0.25 * (values[:-1, :-1] + values[:-1, 1:] + values[1:, :-1] + values[1:, 1:])
    c = (np.arange(a) + 0.5) / a * (grid.resolution - 1)
    rows, cols = np.broadcast_to(c[:, None], (a, a)), np.broadcast_to(c[None, :], (a, a))
    return ndimage.map_coordinates(values, [rows, cols], order=1, mode="nearest")


def build_splat(class_idx: np.ndarray, colors: np.ndarray, classes: list[str], grid: TerrainGrid, a: int,
                tiles: list[TextureTile], opts: TerrainOptions) -> SplatResult:
    """class_idx: int (R, R) class index per vertex; colors: uint8 (R, R, 3) sRGB
    basemap color seen at each vertex. One layer per texture category present."""
    present = [k for k in range(len(classes)) if (class_idx == k).any()]
    categories: list[str] = []
    for k in present:
        cat = CLASS_TO_CATEGORY[classes[k]]
        if cat not in categories:
            categories.append(cat)
    sigma = max(opts.splat_blend_m / grid.cell_m, 0.0)
    weights = np.empty((a, a, len(categories)), dtype=np.float32)
    layers, blobs, chosen, layer_of_class = [], {}, {}, {}
    for li, cat in enumerate(categories):
        members = [k for k in present if CLASS_TO_CATEGORY[classes[k]] == cat]
        for k in members:
            layer_of_class[classes[k]] = li
        onehot = smooth(np.isin(class_idx, members), sigma)
        weights[:, :, li] = resample_to_texels(onehot, grid, a)
        sel = np.isin(class_idx, members)
        target = tuple(float(v) / 255.0 for v in colors[sel].mean(axis=0)) if sel.any() else None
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
