"""A sketch's world as a tiled world.

Global and coarse (once, `plan_sketch_world`): the sketch's ground layout and the
world built on it at the sketch's world grid (`sketch.build.sketch_world`), then
the direct route's terrain stages on that grid (`sketch.direct.finish_terrain`:
water bodies, roads flattened, the world's terrain layers and their textures) and
its objects (`sketch.direct.place_objects`: prefabs, trees, the detail layers'
definitions). That fixes everything the tiles share: the world's one height range
(the coarse heights bound every tile's: a tile interpolates them), the layers, the
water, the placements.

Per tile (`compile_tile`, a Dask task): heights at exactly the world-grid vertices
the tile owns, bilinear in the coarse heights at coordinates computed from the
vertices' integer world indices (so the vertex two tiles share gets the same float
and the same 16-bit code in both), classes at those vertices (nearest), the splat
over the tile grown by the plan's margin (the world's layers in the world's order)
cropped to the tile, and the details from that splat. A tile holds only its own
arrays and the coarse layout.
"""
from __future__ import annotations

import hashlib
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from types import SimpleNamespace

import numpy as np
from scipy import ndimage

from ..bundle.codecs import png_bytes, quantize_heights
from ..defaults import CompileOptions, SketchOptions, TerrainOptions
from ..errors import Problem
from ..terrain import kernels
from ..terrain.grid import TerrainGrid
from ..terrain.splat import blend_fields, layer_shares
from ..world.model import CLASSES
from .plan import TilePlan, plan_tiles


@dataclass
class TileSource:
    """What every tile task needs: the coarse world and the plan (a few tens of MB
    at a 2049 grid; the tiles' own arrays are made in the task)."""

    plan: TilePlan
    heights_m: np.ndarray  # float64 (G, G), row 0 = south: the world's finished coarse heights
    class_idx: np.ndarray  # uint8 (G, G): terrain class per coarse vertex (world.model.CLASSES)
    base_y_m: float  # the world's vertical mapping: y = base + code / 65535 * size_y
    size_y_m: float
    layer_of_class: dict[str, int]  # class name -> the world's layer index
    layers: list  # the world's TerrainLayers (their categories place the details)
    detail_names: list[str]  # the world's detail layers, in order
    terrain_opts: TerrainOptions
    seed: int

    @property
    def coarse_resolution(self) -> int:
        """Vertices a side of the coarse world grid the layout was built on."""
        return self.heights_m.shape[0]


@dataclass
class SketchWorldPlan:
    """A sketch's world planned for tiling: what each tile samples (source), the
    world's spec (shared files, placements, height range), warnings and timings."""

    source: TileSource
    spec: object  # bundle.tiles.WorldSpec (everything but the tiles' arrays)
    warnings: list[Problem] = field(default_factory=list)
    timings_s: dict[str, float] = field(default_factory=dict)


def plan_sketch_world(sketch, opts: SketchOptions, compile_opts: CompileOptions, count: tuple[int, int],
                      tile_resolution: int, on_stage=None) -> SketchWorldPlan:
    """The world of a sketch planned as count tiles of tile_resolution heights: its
    coarse layout and objects built, its spec (shared files, placements, one height
    range) decided; no tile compiled."""
    from .. import __version__
    from ..assets.catalog import load_asset_catalog
    from ..bundle.model import Bundle
    from ..bundle.tiles import WorldSpec
    from ..objects.categories import load_category_map
    from ..defaults import PREVIEW_PNG_LEVEL, PREVIEW_PX, WORLD_PREVIEW_PX
    from ..export.previews.maps import heightmap_preview, placements_preview, splat_preview
    from ..sketch.build import sketch_world
    from ..sketch.direct import finish_terrain, place_objects
    from ..sketch.legend import paint_masks
    from ..textures.catalog import default_library, load_catalog

    stage = on_stage or (lambda name: None)
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    layout, built = sketch_world(sketch, opts, stage)
    timings["layout"] = time.perf_counter() - t0
    world = built.world
    stage("terrain")
    g = world.heights_m.shape[0]
    tiles_lib = load_catalog(Path(compile_opts.textures_catalog)) if compile_opts.textures_catalog else default_library()
    # The coarse terrain on the world's own grid: its splat only decides the layers
    # (and their textures) and the detail definitions; the tiles make their own.
    coarse_opts = replace(compile_opts.terrain, heightmap_resolution=g, alphamap_resolution=None)
    terrain = finish_terrain(world, tiles_lib, coarse_opts, timings)
    stage("objects")
    overrides = load_category_map(Path(compile_opts.objects.categories_path)) if compile_opts.objects.categories_path else {}
    user_assets = load_asset_catalog(Path(compile_opts.objects.assets_catalog)) if compile_opts.objects.assets_catalog else []
    seed = opts.seed if compile_opts.seed is None else compile_opts.seed
    objects = place_objects(world, terrain, overrides, user_assets, seed)
    timings.update(objects.timings_s)

    size = world.options.terrain_size_m
    plan = plan_tiles(count, tile_resolution, world.x0_m, world.z0_m, size, size, compile_opts.terrain.splat_blend_m,
                      compile_opts.terrain.alphamap_resolution)
    t = terrain.terrain
    base_y, size_y = float(t.position_m[1]), float(t.size_m[1])
    stage("previews")
    t0 = time.perf_counter()
    px = int(min(WORLD_PREVIEW_PX, max(PREVIEW_PX, plan.world_resolution[0] - 1)))
    coarse = Bundle(terrain=t, generator_version=__version__, water=terrain.water, prefabs=objects.prefabs,
                    trees=objects.trees, tree_prototypes=objects.tree_prototypes)
    previews = {
        "previews/heightmap.png": png_bytes(heightmap_preview(coarse, px), "RGB", PREVIEW_PNG_LEVEL),
        "previews/splat.png": png_bytes(splat_preview(coarse, px), "RGB", PREVIEW_PNG_LEVEL),
        "previews/placements.png": png_bytes(placements_preview(coarse, px), "RGB", PREVIEW_PNG_LEVEL),
        "previews/sketch.png": png_bytes(paint_masks(sketch.categories, sketch.masks), "RGB", PREVIEW_PNG_LEVEL),
    }
    timings["previews"] = time.perf_counter() - t0
    warnings = list(built.warnings) + list(sketch.warnings) + list(objects.warnings)
    report = {
        "scene": {"source": "world", "seed": seed, "prompt": opts.prompt or f"{built.style.name} scene from a sketch"},
        "sketch": {"path": Path(sketch.path).name, "sha256": sketch.sha256, "categories": sketch.categories,
                   "view": opts.view, "style": built.style.name, "prompt": opts.prompt, "seed": opts.seed,
                   "terrain_size_m": opts.terrain_size_m, "invented": built.invented, "built": built.counts,
                   "route": "direct-tiled", "layout_resolution": g},
        "terrain": {**terrain.report["terrain"], "heightmap_resolution": plan.tile_resolution,
                    "alphamap_resolution": plan.alphamap_resolution, "cell_m": round(plan.cell_m[0], 6),
                    "world_resolution": list(plan.world_resolution), "tile_margin": plan.margin},
        "objects": objects.report,
        "warnings": [w.as_dict() for w in warnings],
        "counts": {"prefabs": len(objects.prefabs), "trees": len(objects.trees), "detail_layers": len(objects.details),
                   "water_bodies": len(terrain.water), "terrain_layers": len(t.layers), "assets": len(objects.assets),
                   "warnings": len(warnings)},
    }
    spec = WorldSpec(
        position_m=(float(world.x0_m), base_y, float(world.z0_m)), size_m=(float(size), size_y, float(size)),
        tile_count=plan.count, heightmap_resolution=plan.tile_resolution, alphamap_resolution=plan.alphamap_resolution,
        layers=list(t.layers), generator_version=__version__,
        detail_resolution=plan.detail_resolution if objects.details else 0,
        details=[replace(d, density=None) for d in objects.details], tree_prototypes=list(objects.tree_prototypes),
        trees=list(objects.trees), prefabs=list(objects.prefabs), water=list(terrain.water), assets=list(objects.assets),
        blobs={**terrain.splat.blobs, **objects.blobs, **previews}, report=report)
    source = TileSource(plan, np.ascontiguousarray(terrain.heights_m, dtype=np.float64),
                        np.ascontiguousarray(terrain.class_idx, dtype=np.uint8), base_y, size_y,
                        dict(terrain.splat.layer_of_class), list(t.layers), [d.name for d in objects.details],
                        compile_opts.terrain, int(seed))
    return SketchWorldPlan(source, spec, warnings, timings)


def _coarse_coords(start: int, count: int, world_vertices: int, coarse: int) -> np.ndarray:
    """Coarse-grid coordinates of world vertices start .. start + count - 1, each a
    function of its own integer index only (so the same in every tile)."""
    return np.arange(start, start + count, dtype=np.int64).astype(np.float64) * (coarse - 1) / (world_vertices - 1)


def tile_heights_m(src: TileSource, index: tuple[int, int]) -> np.ndarray:
    """The world's heights at a tile's vertices, bilinear on the coarse world grid.

    Parameters
    ----------
    src : TileSource
        The coarse world (heights float64 (G, G) meters) and the plan.
    index : (int, int)
        The tile's (i, j): along x (east) and z (north).

    Returns
    -------
    (R, R) float64
        Heights y in meters, row 0 = south; each vertex a function of its world index
        only, so tiles sharing an edge agree there.
    """
    plan = src.plan
    c0, r0 = plan.origin(index)
    cols, rows = plan.world_resolution
    r = plan.tile_resolution
    u = _coarse_coords(c0, r, cols, src.coarse_resolution)
    v = _coarse_coords(r0, r, rows, src.coarse_resolution)
    rr, cc = np.meshgrid(v, u, indexing="ij")
    return ndimage.map_coordinates(src.heights_m, [rr, cc], order=1, mode="nearest")


def _window_classes(src: TileSource, index: tuple[int, int]) -> np.ndarray:
    """uint8 (W, W), W = R + 2 margin: the classes at the window's vertices (nearest
    coarse vertex; clamped beyond the world's edge)."""
    plan = src.plan
    c0, r0 = plan.origin(index)
    cols, rows = plan.world_resolution
    w = plan.tile_resolution + 2 * plan.margin
    g = src.coarse_resolution
    u = np.clip(np.rint(_coarse_coords(c0 - plan.margin, w, cols, g)), 0, g - 1).astype(np.int64)
    v = np.clip(np.rint(_coarse_coords(r0 - plan.margin, w, rows, g)), 0, g - 1).astype(np.int64)
    return src.class_idx[v][:, u]


def tile_splat(src: TileSource, index: tuple[int, int]) -> np.ndarray:
    """The world's layers over a tile, compiled over the margin window (the blend sees across the
    edges) and cropped.

    Parameters
    ----------
    src : TileSource
    index : (int, int)
        The tile's (i, j): along x (east) and z (north).

    Returns
    -------
    (A, A, L) uint8
        Weights summing to 255 per texel, row 0 = south.
    """
    return window_splat(_window_classes(src, index), CLASSES, src.layer_of_class, src.plan, src.terrain_opts)


def window_splat(classes: np.ndarray, class_names: list[str], layer_of_class: dict[str, int], plan: TilePlan,
                 terrain_opts: TerrainOptions) -> np.ndarray:
    """The splat of a tile from the classes at the vertices of the tile grown by the plan's margin,
    cropped to the tile.

    Two tiles whose windows hold the same classes where they overlap get the same
    weights there.

    Parameters
    ----------
    classes : (W, W) uint8
        Indices into class_names at the window's vertices, W = R + 2 margin, row 0 =
        south.
    class_names : list of str
        The class of each index.
    layer_of_class : dict of str to int
        Class name -> the world's layer index.
    plan : TilePlan
        R, margin, A and the cell size in meters.
    terrain_opts : TerrainOptions
        The splat rules.

    Returns
    -------
    (A, A, L) uint8
        Weights summing to 255 per texel, row 0 = south.
    """
    r, m, a = plan.tile_resolution, plan.margin, plan.alphamap_resolution
    w = r + 2 * m
    cx, cz = plan.cell_m
    grid = TerrainGrid(0.0, 0.0, (w - 1) * cx, (w - 1) * cz, w)
    shares = layer_shares(classes, class_names, grid, terrain_opts, fixed_layers=layer_of_class)
    blend_fields(shares.fields, shares.coarse_sigma)
    off = m * a // (r - 1)
    a_w = a + 2 * off
    out = np.zeros((a_w, a_w, shares.fields.shape[0]), dtype=np.uint8)
    kernels.texel_splat(shares.fields, shares.block, w, out)
    return np.ascontiguousarray(out[off:off + a, off:off + a])


def tile_seed(seed: int, index: tuple[int, int]) -> int:
    """The tile's own seed (its details' dither), from the world's and its index."""
    h = hashlib.sha256(f"{int(seed)}:{int(index[0])}:{int(index[1])}".encode()).digest()
    return int.from_bytes(h[:4], "little") % (2**31 - 1)


def tile_details(src: TileSource, index: tuple[int, int], splat: np.ndarray) -> tuple[dict[str, np.ndarray], list[Problem]]:
    """Detail density per world detail layer, from the tile's splat by the direct route's rules
    (objects.compile._details).

    Parameters
    ----------
    src : TileSource
    index : (int, int)
        The tile's (i, j): along x (east) and z (north); seeds its dither.
    splat : (A, A, L) uint8
        The tile's weights (tile_splat), row 0 = south.

    Returns
    -------
    densities : dict of str to (D, D) uint8
        Instances per cell for each of src.detail_names (zeros where none), row 0 = south.
    warnings : list of Problem
        S2S-W160 for a detail layer found that is not one of the world's.
    """
    from ..objects.compile import AssetStore, ObjectsResult, detail_layers

    if not src.detail_names:
        return {}, []
    plan = src.plan
    tw, td = plan.tile_size_m
    terrain = SimpleNamespace(terrain=SimpleNamespace(alphamap_resolution=plan.alphamap_resolution, splat=splat,
                                                      layers=src.layers, size_m=(tw, src.size_y_m, td)))
    result = ObjectsResult()
    found = {d.name: d.density for d in detail_layers(terrain, tile_seed(src.seed, index), AssetStore(result), result)}
    d = plan.detail_resolution
    out = {name: np.ascontiguousarray(found.get(name, np.zeros((d, d), np.uint8)), dtype=np.uint8)
           for name in src.detail_names}
    warnings = [Problem("S2S-W160", f"tile {list(index)}: detail layer {name!r} is not one of the world's; left out",
                        actual=name) for name in found if name not in out]
    return out, warnings


def compile_tile(src: TileSource, index: tuple[int, int]):
    """One tile's arrays (bundle.tiles.TileData) and its warnings."""
    from ..bundle.tiles import TileData

    heights = quantize_heights(tile_heights_m(src, index), src.base_y_m, src.size_y_m)
    splat = tile_splat(src, index)
    details, warnings = tile_details(src, index, splat)
    return TileData(tuple(int(v) for v in index), heights, splat, details), warnings
