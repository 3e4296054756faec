"""Splatmaps and texture layers from the bird's-eye terrain labels."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..bundle.model import TerrainLayer
from ..defaults import CLASS_TO_CATEGORY, LAYER_METALLIC, TerrainOptions
from ..textures.catalog import TextureTile, pick_tile
from . import kernels
from .filters import block_plan, gaussian
from .grid import TerrainGrid


@dataclass
class SplatResult:
    splat: np.ndarray  # uint8 (A, A, L), row 0 = south
    layers: list[TerrainLayer]
    blobs: dict[str, bytes]  # texture files by bundle path
    layer_of_class: dict[str, int]
    chosen_tiles: dict[str, str]  # layer name -> tile id


def build_splat(class_idx: np.ndarray, colors: np.ndarray, classes: list[str], grid: TerrainGrid, a: int,
                tiles: list[TextureTile], opts: TerrainOptions) -> SplatResult:
    """class_idx: uint8 (R, R) class index per vertex; colors: uint8 (R, R, 3) sRGB
    basemap color seen at each vertex. One layer per texture category present.

    Each layer's weight is its one-hot coverage blurred by splat_blend_m (a Gaussian;
    wide kernels run on k x k block means, filters.block_plan), sampled at the texel
    centers and quantized to sum 255, in two passes over the grid (terrain.kernels)."""
    class_idx = np.ascontiguousarray(class_idx, dtype=np.uint8)
    class_sums, class_counts = kernels.class_color_sums(class_idx, np.ascontiguousarray(colors, dtype=np.uint8),
                                                        len(classes))
    present = np.flatnonzero(class_counts)
    categories: list[str] = []
    for k in present:
        cat = CLASS_TO_CATEGORY[classes[k]]
        if cat not in categories:
            categories.append(cat)
    layer_lut = np.zeros(256, dtype=np.uint8)
    layer_of_class: dict[str, int] = {}
    for k in present:
        li = categories.index(CLASS_TO_CATEGORY[classes[k]])
        layer_lut[k] = li
        layer_of_class[classes[k]] = li
    sigma = max(opts.splat_blend_m / grid.cell_m, 0.0)
    block, coarse_sigma = block_plan(sigma) if sigma > 0 else (1, 0.0)
    side = -(-grid.resolution // block)
    fields = np.empty((len(categories), side, side), dtype=np.float32)
    kernels.block_layer_means(class_idx, layer_lut, block, fields)
    if coarse_sigma > 0:
        for li in range(len(categories)):
            fields[li] = gaussian(fields[li], coarse_sigma)
    splat = np.zeros((a, a, len(categories)), dtype=np.uint8)
    kernels.texel_splat(fields, block, grid.resolution, splat)
    layers, blobs, chosen = [], {}, {}
    for li, cat in enumerate(categories):
        members = [k for k in present if layer_lut[k] == li]
        mean = class_sums[members].sum(axis=0) / class_counts[members].sum()
        target = tuple(float(v) / 255.0 for v in mean)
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
    return SplatResult(splat, layers, blobs, layer_of_class, chosen)
