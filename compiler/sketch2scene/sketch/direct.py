"""A sketch's world straight into the bundle model, with no image in between.

The world knows what a compiler would estimate from a concept image: its heights,
terrain classes and water level are exact, and so are its objects. The heights go
through the terrain's finishing stages (water bodies, roads, splat weights, texture
tiles, encoding) and the objects become prefabs and trees with the assets the
image route would give them; the detail layers follow the splat as they do there.
"""
from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
from scipy import ndimage

from ..assets import procedural
from ..assets.catalog import load_asset_catalog
from ..bundle.model import Prefab, TreeInstance
from ..defaults import DIRECT_ALPHAMAP_MAX, CompileOptions, TerrainOptions
from ..errors import Problem
from ..frame import yaw_to_unity_quat
from ..geometry.camera import OrthoCamera
from ..objects.categories import load_category_map
from ..objects.compile import AssetStore, ObjectsResult, category_rule, detail_layers, prefab_asset, tree_yaw_rad
from ..terrain.calibrate import Calibration
from ..terrain.compile import TerrainResult, encode_terrain, ground_sampler
from ..terrain.grid import TerrainGrid
from ..terrain.roads import flatten_roads
from ..terrain.splat import choose_layers, splat_weights
from ..terrain.water import extract_water
from ..textures.catalog import TextureTile, default_library, load_catalog
from ..world.model import CLASS_COLORS, CLASSES, World, WorldObject
from ..world.render import frame_view

ROAD_CLASSES = ("road",)


def _resampled(world: World, resolution: int) -> tuple[np.ndarray, np.ndarray]:
    """(heights float64 (R, R), class index uint8 (R, R)) of the world on an R x R
    grid over the same square: bilinear heights, nearest classes."""
    g = world.heights_m.shape[0]
    if resolution == g:
        return world.heights_m.astype(np.float64, copy=True), world.labels.astype(np.uint8, copy=True)
    u = np.linspace(0.0, g - 1, resolution)
    rr, cc = np.meshgrid(u, u, indexing="ij")
    heights = ndimage.map_coordinates(world.heights_m, [rr, cc], order=1, mode="nearest")
    labels = world.labels[np.rint(rr).astype(int), np.rint(cc).astype(int)]
    return heights, labels.astype(np.uint8)


def direct_alphamap_resolution(heightmap_resolution: int) -> int:
    """Texels a side of the direct route's splat: 2 (R - 1), at most DIRECT_ALPHAMAP_MAX.
    With R - 1 texels every texel center sits midway between two vertices, where a
    border between two classes is an exact tie that the first layer wins: every
    other material would lose half a texel on each side (a 5 m road 8% of its width)."""
    return max(heightmap_resolution - 1, min(2 * (heightmap_resolution - 1), DIRECT_ALPHAMAP_MAX))


def finish_terrain(world: World, tiles: list[TextureTile], opts: TerrainOptions, timings: dict[str, float]) -> TerrainResult:
    """The world's heights and classes -> the bundle's terrain: water bodies at the
    world's level (the lake beds are the world's), roads flattened as the compiler
    flattens them, splat weights and tiles (by the classes' colors), 16-bit heights."""
    size = world.options.terrain_size_m
    res = opts.heightmap_resolution or world.heights_m.shape[0]
    grid = TerrainGrid(world.x0_m, world.z0_m, size, size, res)
    t0 = time.perf_counter()
    heights, class_idx = _resampled(world, res)
    water_v = class_idx == CLASSES.index("water")
    water = []
    if world.water_level_m is not None and water_v.any():
        # The water bodies of the world's surface (level), over the world's own beds.
        _, water = extract_water(np.where(water_v, world.water_level_m, heights), water_v, grid, opts)
    timings["water"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    heights = flatten_roads(heights, np.isin(class_idx, [CLASSES.index(c) for c in ROAD_CLASSES]), grid, opts)
    timings["roads"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    a = opts.alphamap_resolution or direct_alphamap_resolution(res)
    weights = splat_weights(class_idx, CLASSES, grid, a, opts)
    timings["splat"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    palette = np.rint(np.array([CLASS_COLORS[c] for c in CLASSES]) * 255).astype(np.uint8)
    splat = choose_layers(weights, class_idx, palette[class_idx], CLASSES, tiles)
    timings["layers"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    terrain, (lo, hi) = encode_terrain(grid, heights, water, splat, opts)
    timings["encode"] = time.perf_counter() - t0
    report = {"terrain": {
        "heightmap_resolution": grid.resolution, "alphamap_resolution": a, "cell_m": round(grid.cell_m, 6),
        "hidden_fraction": 0.0, "height_range_m": [round(lo, 4), round(hi, 4)], "water_bodies": len(water),
        "layers": {layer.name: splat.chosen_tiles[layer.name] for layer in splat.layers},
    }}
    calibration = Calibration(scale=1.0, offset_m=0.0, method="world", samples=0)
    return TerrainResult(grid, terrain, heights, np.ones(heights.shape, bool), class_idx, water, splat, calibration,
                         None, [], {}, report)


def _tint(color) -> tuple[float, float, float]:
    c = np.asarray(color, dtype=np.float64)
    return tuple(float(v) for v in np.clip(c / max(float(c.max()), 1e-6), 0, 1))


def place_objects(world: World, terrain: TerrainResult, overrides: dict, user_assets: list, seed: int) -> ObjectsResult:
    """The world's objects as the bundle's prefabs (buildings, bridges, props) and
    trees, standing on the finished terrain; then the detail layers."""
    result = ObjectsResult()
    store = AssetStore(result)
    ground = ground_sampler(terrain.grid, terrain.heights_m)
    counts: dict[str, int] = {}
    protos: set[str] = set()
    t0 = time.perf_counter()
    for obj in world.objects:
        rule = category_rule(obj.category, overrides)
        kind = rule["kind"]
        if kind in ("skip", "detail"):
            counts[kind] = counts.get(kind, 0) + 1
            continue
        x, y, z = obj.position_m
        if kind == "tree":
            species = rule.get("species", "broadleaf")
            if species not in protos:
                protos.add(species)
                result.tree_prototypes.append(store.tree_prototype(species))
            base = float(ground(np.array([x]), np.array([z]))[0])
            result.trees.append(TreeInstance(species, (float(x), base, float(z)),
                                             width_scale=obj.size_m[0] / procedural.TREE_NOMINAL_CROWN_M,
                                             height_scale=obj.height_m / procedural.TREE_NOMINAL_HEIGHT_M,
                                             rotation_rad=tree_yaw_rad(str(obj.id)), color_srgb=_tint(obj.color)))
            counts["tree"] = counts.get("tree", 0) + 1
            continue
        prefab = _prefab(obj, rule.get("archetype", "prop"), ground, store, user_assets)
        result.prefabs.append(prefab)
        counts[rule.get("archetype", "prop")] = counts.get(rule.get("archetype", "prop"), 0) + 1
    result.timings_s["objects"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    result.details = detail_layers(terrain, seed, store, result)
    result.timings_s["details"] = time.perf_counter() - t0
    result.report = {"placed": counts, "instances": len(world.objects)}
    return result


def _prefab(obj: WorldObject, archetype: str, ground, store: AssetStore, user_assets: list) -> Prefab:
    """One prefab of a box or deck object: its footprint, yaw and height as built
    (a deck at its own height: the world set its clearance over the water)."""
    x, y, z = obj.position_m
    w, d = obj.size_m
    h = obj.height_m
    corners = np.asarray(obj.footprint_m, dtype=np.float64)
    base = float(ground(corners[:, 0], corners[:, 1]).min())
    color = tuple(float(v) for v in obj.color)
    chosen = prefab_asset(store, user_assets, obj.category, archetype, w, d, h, color, color)
    if chosen is not None:
        asset_id, scale = chosen
    else:  # a deck floats at its own height
        base = float(y)
        asset_id = store.add(procedural.bridge_deck(w, d), "bridge", "bridge", (-w / 2, -0.4, -d / 2), (w / 2, 1.0, d / 2))
        scale = (1.0, 1.0, 1.0)
    return Prefab(id=f"{archetype}_{obj.id}", asset=asset_id, category=obj.category, position_m=(float(x), base, float(z)),
                  rotation_xyzw=tuple(yaw_to_unity_quat(obj.yaw_rad)), scale=tuple(float(v) for v in scale),
                  footprint_m=[tuple(map(float, p)) for p in obj.footprint_m], source=str(obj.id))


def world_camera(world: World) -> OrthoCamera:
    """The compiler's camera of the world's framed view (previews of a top-view sketch)."""
    v = frame_view(world)
    return OrthoCamera(math.radians(v.azimuth_deg), math.radians(v.elevation_deg), v.pixel_size_m, v.center_m,
                       v.width_px, v.height_px)


def compile_world(world: World, prompt: str, options: CompileOptions | None = None, preview_inputs: dict | None = None,
                  preview_camera: OrthoCamera | None = None, on_stage=None):
    """The bundle model of a world (nothing is written): a CompileResult like the
    image route's, whose report says the route ("source": "world")."""
    from ..pipeline import CompileResult, assemble_bundle, camera_report

    options = options or CompileOptions()
    stage = on_stage or (lambda name: None)
    timings: dict[str, float] = {}
    stage("terrain")
    t0 = time.perf_counter()
    tiles = load_catalog(Path(options.textures_catalog)) if options.textures_catalog else default_library()
    timings["textures"] = time.perf_counter() - t0
    terrain = finish_terrain(world, tiles, options.terrain, timings)
    overrides = load_category_map(Path(options.objects.categories_path)) if options.objects.categories_path else {}
    user_assets = load_asset_catalog(Path(options.objects.assets_catalog)) if options.objects.assets_catalog else []
    seed = options.seed if options.seed is not None else world.options.seed
    stage("objects")
    objects = place_objects(world, terrain, overrides, user_assets, seed)
    timings.update(objects.timings_s)
    warnings: list[Problem] = list(objects.warnings)
    stage("previews")
    t0 = time.perf_counter()
    cam = preview_camera or world_camera(world)
    scene_report = {"source": "world", "width_px": cam.width_px, "height_px": cam.height_px, "classes": CLASSES,
                    "depth_kind": None, "seed": seed, "prompt": prompt, "input_sha256": None, "camera": camera_report(cam)}
    bundle = assemble_bundle(terrain, objects, scene_report, warnings, timings, preview_inputs, cam)
    timings["bundle"] = time.perf_counter() - t0
    return CompileResult(bundle, terrain, objects, warnings, timings)
