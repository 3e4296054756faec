"""Splatmaps and texture layers from the bird's-eye terrain labels, as two stages:
the weights (`splat_weights`, per texel) and the layers' texture tiles
(`choose_layers`, per layer)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..bundle.model import TerrainLayer
from ..defaults import CLASS_TO_CATEGORY, LAYER_METALLIC, SPLAT_COARSE_SIGMA, TerrainOptions
from ..textures.catalog import TextureTile, pick_tile
from . import kernels
from .filters import block_plan, gaussian
from .grid import TerrainGrid


@dataclass
class SplatWeights:
    """The splat of the terrain classes, before texture tiles are chosen."""

    splat: np.ndarray  # uint8 (A, A, L), row 0 = south, sums to 255 per texel
    categories: list[str]  # texture category of each layer
    layer_of_class: dict[str, int]


@dataclass
class SplatResult:
    """The finished splat: weights, the terrain layers with their chosen texture
    tiles, and the tiles' image files by bundle path."""

    splat: np.ndarray  # uint8 (A, A, L), row 0 = south
    layers: list[TerrainLayer]
    blobs: dict[str, bytes]  # texture files by bundle path
    layer_of_class: dict[str, int]
    chosen_tiles: dict[str, str]  # layer name -> tile id


def splat_weights(class_idx: np.ndarray, classes: list[str], grid: TerrainGrid, a: int,
                  opts: TerrainOptions) -> SplatWeights:
    """The splat of the vertices' classes: one layer per texture category present (in order of class index).

    Each layer's weight is its one-hot coverage blurred by splat_blend_m (a Gaussian,
    on k x k block means where wide, filters.block_plan), sampled at the texel
    centers and quantized to sum 255 (terrain.kernels).

    Parameters
    ----------
    class_idx : (R, R) uint8
        Class index per vertex, row 0 = south.
    classes : list of str
        The class of each index (CLASS_TO_CATEGORY maps it to a texture category).
    grid : TerrainGrid
        Its cell_m converts splat_blend_m to cells.
    a : int
        A, texels a side.
    opts : TerrainOptions
        splat_blend_m.

    Returns
    -------
    SplatWeights
        splat uint8 (A, A, L), row 0 = south, 255 per texel.
    """
    shares = layer_shares(class_idx, classes, grid, opts)
    blend_fields(shares.fields, shares.coarse_sigma)
    splat = np.zeros((a, a, len(shares.categories)), dtype=np.uint8)
    kernels.texel_splat(shares.fields, shares.block, grid.resolution, splat)
    return SplatWeights(splat, shares.categories, shares.layer_of_class)


@dataclass
class LayerShares:
    """Per texture layer, the share of its vertices in blocks of the vertex grid:
    the coarse fields the splat is blended from (one pass, not per texel)."""

    fields: np.ndarray  # float32 (L, S, S): the share of each layer's vertices per k x k block
    block: int  # k, vertices per block side
    coarse_sigma: float  # the blend's Gaussian sigma, in blocks
    categories: list[str]  # texture category of each layer
    layer_of_class: dict[str, int]


def layer_shares(class_idx: np.ndarray, classes: list[str], grid: TerrainGrid, opts: TerrainOptions,
                 fixed_layers: dict[str, int] | None = None) -> LayerShares:
    """The splat's first step: one layer per texture category present, and its share of the vertices
    in blocks of the size the blend runs on.

    Parameters
    ----------
    class_idx : (R, R) uint8
        Class index per vertex (ValueError when one is out of range).
    classes : list of str
        The class of each index.
    grid : TerrainGrid
        Its cell_m converts splat_blend_m to cells.
    opts : TerrainOptions
        splat_blend_m.
    fixed_layers : dict of str to int, optional
        Class -> layer: these layers instead (a tile of a world takes the world's,
        present in it or not); its categories are then those of the classes mapped, in
        layer order. ValueError when a class present has none.

    Returns
    -------
    LayerShares
        fields float32 (L, S, S), S = ceil(R / k): each layer's share 0..1 of the
        vertices of each k x k block.
    """
    class_idx = np.ascontiguousarray(class_idx, dtype=np.uint8)
    if class_idx.size and int(class_idx.max()) >= len(classes):  # the kernels index by class unchecked
        raise ValueError(f"class index {int(class_idx.max())} out of range for {len(classes)} classes")
    sigma = max(opts.splat_blend_m / grid.cell_m, 0.0)
    block, coarse_sigma = block_plan(sigma, SPLAT_COARSE_SIGMA) if sigma > 0 else (1, 0.0)
    categories: list[str] = []
    layer_of_class: dict[str, int] = {}
    layer_lut = np.full(len(classes), -1, dtype=np.int64)
    if fixed_layers is not None:
        layer_of_class = dict(fixed_layers)
        categories = [""] * (max(layer_of_class.values(), default=-1) + 1)
        for name, li in layer_of_class.items():
            categories[li] = CLASS_TO_CATEGORY[name]
            layer_lut[classes.index(name)] = li
        if int((layer_lut[class_idx] < 0).any()):
            raise ValueError("a class present has no layer in fixed_layers")
    else:
        for k in np.flatnonzero(kernels.class_presence(class_idx, len(classes))):
            cat = CLASS_TO_CATEGORY[classes[k]]
            if cat not in categories:
                categories.append(cat)
            layer_lut[k] = layer_of_class[classes[k]] = categories.index(cat)
    side = -(-grid.resolution // block)
    fields = np.empty((len(categories), side, side), dtype=np.float32)
    kernels.block_layer_shares(class_idx, layer_lut, block, fields)
    return LayerShares(fields, block, coarse_sigma, categories, layer_of_class)


def blend_fields(fields: np.ndarray, coarse_sigma: float) -> None:
    """The splat's blend, in place: each layer's shares blurred by the Gaussian of coarse_sigma blocks.

    Parameters
    ----------
    fields : (L, S, S) float32
        LayerShares.fields; overwritten.
    coarse_sigma : float
        The Gaussian's sigma, blocks; <= 0: no blur.
    """
    if coarse_sigma > 0:
        for li in range(fields.shape[0]):
            fields[li] = gaussian(fields[li], coarse_sigma)


def choose_layers(weights: SplatWeights, class_idx: np.ndarray, colors: np.ndarray, classes: list[str],
                  tiles: list[TextureTile]) -> SplatResult:
    """Per layer, the texture tile of its category closest (CIELAB) to the mean basemap color of its vertices.

    Parameters
    ----------
    weights : SplatWeights
    class_idx : (R, R) uint8
        Class index per vertex.
    colors : (R, R, 3) uint8
        The basemap color seen at each vertex, sRGB.
    classes : list of str
        The class of each index.
    tiles : list of TextureTile
        The texture library.

    Returns
    -------
    SplatResult
        The weights, a TerrainLayer per layer and the tiles' PNGs by bundle path
        (textures/{layer}_{category}_albedo.png, _normal.png).
    """
    class_sums, class_counts = kernels.class_color_sums(np.ascontiguousarray(class_idx, dtype=np.uint8),
                                                        np.ascontiguousarray(colors, dtype=np.uint8), len(classes))
    layers, blobs, chosen = [], {}, {}
    for li, cat in enumerate(weights.categories):
        members = [classes.index(c) for c, layer in weights.layer_of_class.items() if layer == li]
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
    return SplatResult(weights.splat, layers, blobs, weights.layer_of_class, chosen)
