"""Terrain stage: a loaded scene -> heightmap, water bodies, flattened roads, splat
layers. Each step is a small function; `compile_terrain` runs them in order and
times each one."""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..bundle.codecs import quantize_heights
from ..bundle.model import Terrain, WaterBody
from ..defaults import DEPTH_DENOISE_MIN_PX, HEIGHT_MARGIN_MIN_M, HIDDEN_WARN_SHARE, TerrainOptions
from ..errors import Problem, fail
from ..scene.loader import Scene
from ..textures.catalog import TextureTile
from .calibrate import Calibration, calibrate_depth
from .filters import denoise_depth, depth_noise_m
from . import kernels
from .grid import TerrainGrid, resolution_for
from .heightfield import back_slope, bounded_fill, build_slices, fill_holes, sample_bev, sight_limits, tile_side_tops
from .labels import infer_hidden_labels, labels_from_sources
from .roads import flatten_roads
from .splat import SplatResult, choose_layers, splat_weights
from .water import dry_hidden_banks, extract_water, level_shores


@dataclass
class TerrainResult:
    """The terrain stage's output: the bundle's Terrain and what the objects stage
    stands on (grid, heights, water bodies, the calibrated depth), with warnings,
    seconds per step and the report's terrain section."""

    grid: TerrainGrid
    terrain: Terrain
    heights_m: np.ndarray  # float64 (R, R) final heights
    visible: np.ndarray  # bool (R, R): vertex seen in the image (not filled)
    class_idx: np.ndarray  # uint8 (R, R) terrain class per vertex
    water: list[WaterBody]
    splat: SplatResult
    calibration: Calibration
    depth_m: np.ndarray | None = None  # calibrated metric basemap depth (H, W), NaN = no terrain
    warnings: list[Problem] = field(default_factory=list)
    timings_s: dict[str, float] = field(default_factory=dict)
    report: dict[str, Any] = field(default_factory=dict)


class _Timer:
    def __init__(self) -> None:
        self.timings: dict[str, float] = {}

    def __call__(self, name: str):
        timer = self

        class _Stage:
            def __enter__(self):
                self.t0 = time.perf_counter()

            def __exit__(self, *exc):
                timer.timings[name] = timer.timings.get(name, 0.0) + time.perf_counter() - self.t0

        return _Stage()


def terrain_grid(scene: Scene, extent_xz: np.ndarray, opts: TerrainOptions) -> TerrainGrid:
    """The terrain's grid: opts.extent_m where given, else the scene's terrain size (or the square
    around the reprojected points) centered on their extent.

    Parameters
    ----------
    scene : Scene
        Its terrain_size_m and camera (the resolution follows its pixel size).
    extent_xz : (2, 2) float
        [[x_min, z_min], [x_max, z_max]] of the reprojected points, meters, Unity frame.
    opts : TerrainOptions
        extent_m and heightmap_resolution, when given.

    Returns
    -------
    TerrainGrid
        R x R vertices, R = 2^n + 1 (resolution_for) unless given.
    """
    if opts.extent_m is not None:
        x0, z0, sx, sz = (float(v) for v in opts.extent_m)
        res = opts.heightmap_resolution or resolution_for(max(sx, sz), scene.camera.pixel_size_m)
        return TerrainGrid(x0, z0, sx, sz, res)
    lo, hi = extent_xz[0], extent_xz[1]
    center = (lo + hi) / 2
    if scene.terrain_size_m is not None:
        sx, sz = scene.terrain_size_m
    else:
        side = float(max(hi - lo))
        sx = sz = max(side, 1.0)
    res = opts.heightmap_resolution or resolution_for(max(sx, sz), scene.camera.pixel_size_m)
    return TerrainGrid(float(center[0] - sx / 2), float(center[1] - sz / 2), float(sx), float(sz), res)


@dataclass
class Heightfield:
    """The bird's-eye terrain before water and roads shape it."""

    grid: TerrainGrid
    heights_m: np.ndarray  # float64 (R, R), hidden ground filled
    visible: np.ndarray  # bool (R, R): vertex seen in the image
    source_px: np.ndarray  # int64 (R, R): flat index of the nearest source pixel, -1 where hidden
    depth_m: np.ndarray  # calibrated metric basemap depth (H, W), NaN = no terrain
    calibration: Calibration
    warnings: list[Problem] = field(default_factory=list)


def reconstruct_heightfield(scene: Scene, opts: TerrainOptions, timer: _Timer | None = None) -> Heightfield:
    """Depth -> metric depth -> per-column slices -> bird's-eye samples -> filled
    heightmap (stages calibrate, unproject, rasterize, fill)."""
    timer = timer or _Timer()
    cam = scene.camera
    warnings: list[Problem] = []
    water_class = scene.classes.index("water") if "water" in scene.classes else None
    water_px = (scene.labels == water_class) if water_class is not None else None
    with timer("calibrate"):
        depth, calib, calib_warnings = calibrate_depth(cam, scene.depth, scene.valid, water_px, scene.depth_kind,
                                                       scene.doc.get("depth"), opts.calibration)
        warnings += calib_warnings
    with timer("unproject"):
        # Per-pixel depth noise roughens the surface by steps no ground has; smoothed
        # where it is measurable, the calibrated depth kept as it is for the objects.
        noise_m = depth_noise_m(depth)
        terrain_depth = depth
        if noise_m > DEPTH_DENOISE_MIN_PX * cam.pixel_size_m:
            terrain_depth = denoise_depth(depth, noise_m)
            warnings.append(Problem("S2S-W107", f"the depth map is noisy: {noise_m:.3g} m per pixel "
                                    f"({noise_m / cam.pixel_size_m:.2f} pixel sizes); it was smoothed, edge-preserving",
                                    file=scene.doc["depth"]["path"], actual=round(float(noise_m), 4),
                                    expected=f"<= {DEPTH_DENOISE_MIN_PX * cam.pixel_size_m:.4g}"))
        # The tile's side walls, where the scene shows them, give the height of its
        # edge: one sample per column at the top of the wall.
        every_px = np.where(np.isfinite(scene.depth), calib.to_metric(scene.depth), np.nan)
        side_cols, side_rows, terrain_rows = tile_side_tops(np.where(np.isfinite(depth), depth, every_px),
                                                            np.isfinite(depth), cam)
        with_sides = terrain_depth.copy()
        with_sides[side_rows, side_cols] = every_px[side_rows, side_cols]
        del every_px
        slices = build_slices(cam, with_sides)  # calibrated depth: NaN = no terrain
        # A side sample takes its labels from its column's lowest terrain pixel.
        src = slices.src[side_cols]  # (n, H) the side columns' samples
        on_side = src == (side_rows * cam.width_px + side_cols)[:, None]
        slices.src[side_cols] = np.where(on_side, (terrain_rows * cam.width_px + side_cols)[:, None], src)
        if not slices.counts.any():
            raise fail("S2S-E107", "the depth map has no valid terrain pixel", file=scene.doc["depth"]["path"])
        grid = terrain_grid(scene, slices.extent_xz, opts)
    with timer("rasterize"):
        xs, zs = grid.vertex_xz()
        max_gap = opts.occlusion_gap_factor * cam.level_ground_spacing_m
        bev = sample_bev(slices, cam, xs[0], zs[:, 0], max_gap)
        visible = bev.visible
        if not visible.any():
            raise fail("S2S-E107", "no terrain sample falls inside the terrain extent", file=scene.doc["depth"]["path"])
    with timer("fill"):
        heights = fill_holes(bev.height_m, visible, opts.fill_relax_iterations)
        if opts.hidden_prior != "none" and not visible.all():
            limits = sight_limits(slices, cam, np.isfinite(depth), xs[0], zs[:, 0], visible,
                                  back_slope(heights, visible, grid.cell_m, cam, opts.back_slope_quantile))
            heights = bounded_fill(heights, visible, limits, opts)
        del slices
        hidden = 1.0 - float(visible.mean())
        if hidden > HIDDEN_WARN_SHARE:
            warnings.append(Problem("S2S-W102", f"{hidden:.0%} of the terrain was hidden or outside the image and was filled",
                                    actual=round(hidden, 4)))
    return Heightfield(grid, heights, visible, bev.source_px, depth, calib, warnings)


def compile_terrain(scene: Scene, tiles: list[TextureTile], opts: TerrainOptions) -> TerrainResult:
    """The terrain of a scene: depth calibrated to meters, the heightfield (R, R)
    from the basemap's slices with hidden ground filled, water bodies with their
    beds carved, roads flattened, the splat weights and the texture tile of each
    layer (picked from `tiles`).

    Parameters
    ----------
    scene : Scene
        The loaded scene folder.
    tiles : list of TextureTile
        The texture library the layers pick from.
    opts : TerrainOptions

    Returns
    -------
    TerrainResult
    """
    timer = _Timer()
    water_class = scene.classes.index("water") if "water" in scene.classes else None
    relief = reconstruct_heightfield(scene, opts, timer)
    grid, heights, visible, calib, depth = relief.grid, relief.heights_m, relief.visible, relief.calibration, relief.depth_m
    warnings = relief.warnings
    with timer("labels"):
        class_idx, colors = labels_from_sources(visible, relief.source_px, scene.labels, scene.basemap)
        del relief
        drawn = np.isin(class_idx, [k for k, c in enumerate(scene.classes) if c in ("water", "road", "path", "gravel")])
        class_idx = infer_hidden_labels(class_idx, visible, heights, grid.cell_m, len(scene.classes), keep=drawn)
        if water_class is not None:
            class_idx = dry_hidden_banks(class_idx, water_class, heights, visible)
    with timer("water"):
        water_v = class_idx == water_class if water_class is not None else np.zeros_like(visible)
        heights = level_shores(heights, water_v, grid, opts, visible)
        heights, water = extract_water(heights, water_v, grid, opts, visible)
    with timer("roads"):
        road_classes = [k for k, c in enumerate(scene.classes) if c in ("road", "path", "gravel")]
        heights = flatten_roads(heights, np.isin(class_idx, road_classes), grid, opts)
    with timer("splat"):
        a = opts.alphamap_resolution or grid.resolution - 1
        weights = splat_weights(class_idx, scene.classes, grid, a, opts)
    with timer("layers"):
        splat = choose_layers(weights, class_idx, colors, scene.classes, tiles)
    with timer("encode"):
        terrain, (lo, hi) = encode_terrain(grid, heights, water, splat, opts)
    report = {
        "terrain": {
            "heightmap_resolution": grid.resolution,
            "alphamap_resolution": a,
            "cell_m": round(grid.cell_m, 6),
            "hidden_fraction": round(1.0 - float(visible.mean()), 6),
            "height_range_m": [round(lo, 4), round(hi, 4)],
            "water_bodies": len(water),
            "layers": {layer.name: splat.chosen_tiles[layer.name] for layer in splat.layers},
        },
        "calibration": {"kind": scene.depth_kind, "method": calib.method, "scale": round(calib.scale, 9),
                        "scale_rel_sigma": round(calib.rel_sigma, 6), "offset_m": round(calib.offset_m, 6),
                        "offset_sigma_m": round(calib.offset_sigma_m, 6), "offset_method": calib.offset_method,
                        "shift": None if calib.shift is None else round(calib.shift, 9), "samples": calib.samples,
                        "cues": [c.as_dict() for c in calib.cues]},
    }
    return TerrainResult(grid, terrain, heights, visible, class_idx, water, splat, calib, depth, warnings, timer.timings, report)


def encode_terrain(grid: TerrainGrid, heights: np.ndarray, water: list[WaterBody], splat: SplatResult,
                   opts: TerrainOptions) -> tuple[Terrain, tuple[float, float]]:
    """The bundle's terrain: heights quantized to 16 bits over their range and the water levels',
    with a margin (height_margin_frac, at least HEIGHT_MARGIN_MIN_M) above and below; the splat's maps and layers as
    chosen.

    Parameters
    ----------
    grid : TerrainGrid
        The position (x0_m, z0_m) and size in x and z.
    heights : (R, R) float64
        Heights y in meters, row 0 = south.
    water : list of WaterBody
        Their level_m widen the range.
    splat : SplatResult
        The splat (A, A, L) uint8 and its layers.
    opts : TerrainOptions
        height_margin_frac.

    Returns
    -------
    terrain : Terrain
        Unity frame, meters; heights uint16 (R, R).
    range_m : (float, float)
        (lo, hi): the lowest and highest of the heights and water levels, meters.
    """
    lo = min([float(heights.min())] + [w.level_m for w in water])
    hi = max([float(heights.max())] + [w.level_m for w in water])
    margin = max((hi - lo) * opts.height_margin_frac, HEIGHT_MARGIN_MIN_M)
    base, size_y = lo - margin, (hi - lo) + 2 * margin
    terrain = Terrain(position_m=(grid.x0_m, base, grid.z0_m), size_m=(grid.size_x_m, size_y, grid.size_z_m),
                      heights=quantize_heights(heights, base, size_y), splat=splat.splat, layers=splat.layers)
    return terrain, (lo, hi)


@dataclass(frozen=True, eq=False)
class GroundSampler:
    """(x, z) -> bilinear terrain height y, meters (kernels.ground_at: the box fit
    samples the same function inside its compiled loss)."""

    grid: TerrainGrid
    heights_m: np.ndarray  # float64 (R, R), row 0 = south

    def __call__(self, x: np.ndarray, z: np.ndarray) -> np.ndarray:
        x, z = np.asarray(x, dtype=np.float64), np.asarray(z, dtype=np.float64)
        out = np.empty(x.size)
        g = self.grid
        kernels.ground_heights(self.heights_m, float(g.x0_m), float(g.z0_m), float(g.size_x_m), float(g.size_z_m),
                               np.ascontiguousarray(x.ravel()), np.ascontiguousarray(z.ravel()), out)
        return out.reshape(x.shape)


def ground_sampler(grid: TerrainGrid, heights_m: np.ndarray) -> GroundSampler:
    """A function of (x, z) giving the bilinear terrain height (the one the box fit's compiled loss samples).

    Parameters
    ----------
    grid : TerrainGrid
    heights_m : (R, R) array_like of float
        Heights y in meters, row 0 = south.

    Returns
    -------
    GroundSampler
        Called with x, z (any shape, meters, Unity frame), returns float64 heights y in
        meters of that shape.
    """
    return GroundSampler(grid, np.ascontiguousarray(heights_m, dtype=np.float64))
