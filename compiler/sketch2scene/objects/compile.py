"""Objects stage: instances -> prefab placements, trees, detail layers and assets."""
from __future__ import annotations

import hashlib
import math
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field, replace
from typing import Any

import numba
import numpy as np
from scipy import ndimage

from ..assets import procedural
from ..assets.catalog import AssetEntry, pick_asset
from ..bundle.codecs import png_bytes
from ..bundle.model import Asset, DetailLayer, Prefab, TreeInstance, TreePrototype, WaterBody
from ..defaults import (
    BRIDGE_DECK_TOP_ABOVE_M,
    BRIDGE_SPAN_MAX_STEPS,
    BRIDGE_SPAN_STEP_M,
    BRIDGE_WET_MARGIN_M,
    BUILDING_FLAT_ROOF_ASPECT,
    CATEGORY_MAP,
    DEFAULT_CATEGORY,
    DETAIL_EXCLUDED_CATEGORIES,
    DETAIL_EXCLUDED_MAX_SHARE,
    DETAIL_FLOWER_COLORS_SRGB,
    DETAIL_MAX_PER_CELL,
    DETAIL_MAX_RESOLUTION,
    DETAIL_RULES,
    HIDDEN_CROWN_MIN_SEEN,
    OBJECT_FALLBACK_SRGB,
    TREE_BEND_FACTOR,
    TREE_FOOT_HIDDEN_DILATE_PX,
    TREE_MISSED_TRUNK_PER_LONG,
    TREE_MISSED_TRUNK_ROWS,
    TREE_YAW_STEPS,
    ObjectOptions,
)
from ..errors import Problem
from ..frame import yaw_to_unity_quat
from ..geometry.planar import min_area_rect
from ..scene.loader import Scene
from ..scene.objects_loader import Instance
from ..terrain.compile import TerrainResult, ground_sampler
from .footprint import box_corners, estimate_tree, fit_box, roof_pixels, window_margin_px
from .scatter import blue_noise, grass_billboard


@dataclass
class ObjectsResult:
    """The objects stage's output: placements (Unity frame, meters, radians), tree
    prototypes, detail layers, the assets they use and their files (bundle path ->
    bytes), warnings, the report's counts and seconds per step."""

    prefabs: list[Prefab] = field(default_factory=list)
    trees: list[TreeInstance] = field(default_factory=list)
    tree_prototypes: list[TreePrototype] = field(default_factory=list)
    details: list[DetailLayer] = field(default_factory=list)
    assets: list[Asset] = field(default_factory=list)
    blobs: dict[str, bytes] = field(default_factory=dict)
    warnings: list[Problem] = field(default_factory=list)
    report: dict[str, Any] = field(default_factory=dict)
    timings_s: dict[str, float] = field(default_factory=dict)


class AssetStore:
    """The bundle's assets by content: identical .glb bytes are stored once.

    Parameters
    ----------
    result : ObjectsResult
        Where added assets go: their .glb bytes into `result.blobs` (under
        assets/<id>.glb) and their entries into `result.assets`.
    """

    def __init__(self, result: ObjectsResult):
        self.result = result
        self.by_hash: dict[str, str] = {}

    def add(self, glb: bytes, stem: str, category: str, bounds_min, bounds_max) -> str:
        """The asset id of `glb` (bytes of a .glb), adding it under the id
        `<stem>_<first 8 hex of its sha256>` unless the same bytes are stored.
        bounds_min, bounds_max: (3,) its box in meters, Unity frame."""
        digest = hashlib.sha256(glb).hexdigest()[:12]
        if digest in self.by_hash:
            return self.by_hash[digest]
        asset_id = f"{stem}_{digest[:8]}"
        path = f"assets/{asset_id}.glb"
        self.result.blobs[path] = glb
        self.result.assets.append(Asset(asset_id, path, category, tuple(map(float, bounds_min)), tuple(map(float, bounds_max))))
        self.by_hash[digest] = asset_id
        return asset_id

    def tree_prototype(self, species: str) -> TreePrototype:
        """The tree prototype of a species with its procedural asset (added once)."""
        h, r = procedural.TREE_NOMINAL_HEIGHT_M, procedural.TREE_NOMINAL_CROWN_M / 2
        asset_id = self.add(procedural.tree(species), f"tree_{species}", "tree", (-r, 0, -r), (r, h, r))
        return TreePrototype(species, asset_id, bend_factor=TREE_BEND_FACTOR)


def tree_yaw_rad(key: str) -> float:
    """A tree's rotation about +Y in radians, 0..2 pi in TREE_YAW_STEPS steps, drawn
    from the sha256 of `key` (its instance id): stable across runs and orders."""
    return (int(hashlib.sha256(key.encode()).hexdigest()[:8], 16) % TREE_YAW_STEPS) / TREE_YAW_STEPS * 2 * math.pi


def _color(image: np.ndarray | None, mask: np.ndarray) -> tuple[float, float, float]:
    if image is None or not mask.any():
        return OBJECT_FALLBACK_SRGB
    return tuple(float(v) / 255.0 for v in np.median(image[mask], axis=0))


def category_rule(category: str, overrides: dict[str, dict[str, str]]) -> dict[str, str]:
    """What an instance category becomes: {"kind": prefab|tree|detail|skip, and the
    kind's field (archetype, species or detail)}; the user's map first, then
    defaults.CATEGORY_MAP, else DEFAULT_CATEGORY. Categories match case-insensitively."""
    key = category.lower()
    return overrides.get(key) or CATEGORY_MAP.get(key) or DEFAULT_CATEGORY


@dataclass
class _Window:
    """An instance's window of the image (per-instance work costs its own pixels,
    not the image's): its mask (h, w) bool, the window's [0, 0] in image pixels
    (row, col), and the depth (h, w) float m, all instances' union (h, w) bool and
    the reference image (h, w, 3) uint8 or None over the window."""

    mask: np.ndarray
    origin: tuple[int, int]
    depth_m: np.ndarray
    union: np.ndarray
    image: np.ndarray | None


def _windows(scene: Scene, instances: list[Instance], rules: list[dict], depth_m: np.ndarray,
             opts: ObjectOptions) -> list[_Window | None]:
    """The window of each instance to place; None where it is skipped, a detail, or
    smaller than opts.min_mask_px."""
    union = np.zeros(scene.depth.shape, bool)
    for inst in instances:
        r0, c0 = inst.origin
        union[r0 : r0 + inst.crop.shape[0], c0 : c0 + inst.crop.shape[1]] |= inst.crop
    image = scene.reference

    def window(inst: Instance) -> _Window:
        mask, origin = inst.window(window_margin_px(*inst.crop.shape))
        rows_w, cols_w = slice(origin[0], origin[0] + mask.shape[0]), slice(origin[1], origin[1] + mask.shape[1])
        return _Window(mask, origin, depth_m[rows_w, cols_w], union[rows_w, cols_w],
                       image[rows_w, cols_w] if image is not None else None)

    return [window(inst) if rule["kind"] not in ("skip", "detail") and inst.area_px >= opts.min_mask_px else None
            for inst, rule in zip(instances, rules)]


def _fit_boxes(windows: list[_Window | None], rules: list[dict], cam, ground, opts: ObjectOptions) -> dict[int, Any]:
    """{instance index: its fitted box (footprint.fit_box) or None} of every prefab.

    Box fits are independent and their loss runs without the GIL: one per core,
    each the same as alone (results are taken in instance order)."""
    prefabs = [k for k, (rule, win) in enumerate(zip(rules, windows)) if win is not None and rule["kind"] != "tree"]

    def fit(k: int):
        w = windows[k]
        return fit_box(w.mask, w.union & ~w.mask, w.depth_m, cam, ground, w.image, w.origin)

    workers = opts.fit_workers if opts.fit_workers is not None else numba.get_num_threads()
    with ThreadPoolExecutor(max_workers=max(1, min(workers, len(prefabs)))) as pool:
        return dict(zip(prefabs, pool.map(fit, prefabs)))


@dataclass
class _TreeFits:
    """First-pass tree estimates {instance index: estimate or None}, whether each
    tree's foot is hidden, and what the trees whose foot is seen measured: the
    median ratio of foot-below-top to crown rows of those whose trunk is seen, and
    their median foot-below-top (image rows), None with too few of them, and how
    far below its mask a trunk the mask missed may reach (image rows; None with too
    few): TREE_MISSED_TRUNK_ROWS, plus TREE_MISSED_TRUNK_PER_LONG per share of the
    seen trunks that show two rows or more. A trunk seen as one row is about a row
    long or less; where most are, the trunks missed are mostly those too short to
    cover the next pixel center, and the ratio of the seen ones, the longer trunks,
    would put their feet too far down."""

    fits: dict[int, Any]
    foot_hidden: dict[int, bool]
    foot_ratio: float | None
    foot_below_top_rows: float | None
    missed_trunk_max_rows: float | None = None


def _fit_trees(windows: list[_Window | None], rules: list[dict], cam, ground, opts: ObjectOptions) -> _TreeFits:
    """Trees in two passes, this the first: those whose foot is seen measure how far
    below the top the foot lies (in rows, and relative to the crown's rows), for
    those whose trunk the mask missed (or whose foot another object hides)."""
    fits: dict[int, object] = {}
    foot_hidden: dict[int, bool] = {}
    for k, (rule, w) in enumerate(zip(rules, windows)):
        if w is not None and rule["kind"] == "tree":
            fits[k] = estimate_tree(w.mask, w.depth_m, cam, ground, w.origin)
            foot_hidden[k] = _foot_hidden(w.mask, w.union)
    seen = [e for k, e in fits.items() if e is not None and not foot_hidden[k] and e.trunk_gap_rows is not None]
    ratios = [e.foot_below_top_rows / e.crown_rows for e in seen]
    heights_rows = [e.foot_below_top_rows for e in seen]
    long_share = float(np.mean([e.trunk_gap_rows >= 2.0 for e in seen])) if seen else 0.0
    enough = len(seen) >= opts.min_trunks_seen
    return _TreeFits(fits, foot_hidden, float(np.median(ratios)) if enough else None,
                     float(np.median(heights_rows)) if enough else None,
                     TREE_MISSED_TRUNK_ROWS + TREE_MISSED_TRUNK_PER_LONG * long_share if enough else None)


def _place_tree(k: int, inst: Instance, rule: dict, w: _Window, trees: _TreeFits, cam, ground, grid,
                store: AssetStore, result: ObjectsResult, hidden_base: list[bool]) -> bool:
    """The second pass of one tree: re-estimated with what the seen trees measured
    (where its own foot or trunk was not seen, or its trunk meets an occlusion edge),
    then added to result.trees (with its prototype, once per species). False when
    there is no ground under it."""
    est = trees.fits[k]
    if est is not None and trees.foot_hidden[k] and trees.foot_below_top_rows is not None:
        est = estimate_tree(w.mask, w.depth_m, cam, ground, w.origin, foot_below_top_rows=trees.foot_below_top_rows)
    elif est is not None and trees.foot_ratio is not None:
        est = estimate_tree(w.mask, w.depth_m, cam, ground, w.origin, foot_ratio=trees.foot_ratio,
                            missed_trunk_max_rows=trees.missed_trunk_max_rows)
    if est is None or not _inside(grid, est.base_m[0], est.base_m[2]):
        return False
    species = rule.get("species", "broadleaf")
    if species not in {p.id for p in result.tree_prototypes}:
        result.tree_prototypes.append(store.tree_prototype(species))
    color = np.array(_color(w.image, w.mask))
    tint = tuple(float(v) for v in np.clip(color / max(color.max(), 1e-6), 0, 1))
    # A tree whose base is hidden behind another object shows only part of its crown.
    hidden_base.append(trees.foot_hidden[k])
    result.trees.append(TreeInstance(species, est.base_m,
                                     width_scale=est.crown_width_m / procedural.TREE_NOMINAL_CROWN_M,
                                     height_scale=est.height_m / procedural.TREE_NOMINAL_HEIGHT_M,
                                     rotation_rad=tree_yaw_rad(inst.id), color_srgb=tint))
    return True


def _place_prefab(inst: Instance, rule: dict, w: _Window, box, cam, ground, grid, terrain: TerrainResult,
                  store: AssetStore, user_assets: list[AssetEntry], opts: ObjectOptions) -> Prefab | None:
    """One prefab from its fitted box: the user's asset or the procedural archetype,
    colored by the wall and roof pixels; a bridge gets a deck spanning the water.
    None when there is no ground under it."""
    if box is None or not _inside(grid, *box.center_m):
        return None
    archetype = rule.get("archetype", "prop")
    roof = roof_pixels(w.mask, w.image)
    wall_mask = w.mask & ~roof if roof is not None else w.mask
    wall_c, roof_c = _color(w.image, wall_mask), _color(w.image, roof if roof is not None else w.mask)
    yaw, width, depth, h = box.yaw_rad, box.width_m, box.depth_m, box.height_m
    cx, cz = box.center_m
    base_y = box.base_y_m
    footprint = box.corners()
    chosen = prefab_asset(store, user_assets, inst.category, archetype, width, depth, h, wall_c, roof_c)
    if chosen is not None:
        asset_id, scale = chosen
    else:  # a bridge
        deck = _deck_from_mask(w.mask, w.origin, cam, terrain.water, opts.bridge_clearance_m)
        if deck is not None:  # a deck floats over water: the ground-standing box fit does not apply
            (cx, cz), yaw, width, depth = deck
        (cx, cz), yaw, width, depth, base_y = _span_water((cx, cz), yaw, width, depth, terrain.water, ground,
                                                          opts.bridge_clearance_m)
        footprint = box_corners(cx, cz, yaw, width, depth)
        glb = procedural.bridge_deck(width, depth)
        asset_id = store.add(glb, "bridge", "bridge", (-width / 2, -0.4, -depth / 2), (width / 2, 1.0, depth / 2))
        scale = (1.0, 1.0, 1.0)
    return Prefab(id=f"{archetype}_{inst.id}", asset=asset_id, category=inst.category,
                  position_m=(cx, base_y, cz), rotation_xyzw=tuple(yaw_to_unity_quat(yaw)),
                  scale=tuple(float(v) for v in scale), footprint_m=[tuple(map(float, p)) for p in footprint],
                  source=inst.id)


def compile_objects(scene: Scene, instances: list[Instance], terrain: TerrainResult, opts: ObjectOptions,
                    overrides: dict[str, dict[str, str]], user_assets: list[AssetEntry]) -> ObjectsResult:
    """The objects stage of a scene folder: instances -> prefabs, trees, detail
    layers and their assets, standing on the compiled terrain.

    Parameters
    ----------
    scene : Scene
        The loaded scene: camera, depth (H, W) and reference image (H, W, 3) uint8.
    instances : list of Instance
        objects.json's instances, masks in image pixels.
    terrain : TerrainResult
        The finished terrain: its grid, heights (R, R) m, water bodies and splat.
    opts : ObjectOptions
    overrides : dict
        The user's category map (objects.categories.load_category_map).
    user_assets : list of AssetEntry
        The user's asset library, tried before the procedural assets.

    Returns
    -------
    ObjectsResult
        Placements in the Unity frame (meters, radians), assets, warnings
        (S2S-W104 for instances not placed), counts and timings.
    """
    result = ObjectsResult()
    store = AssetStore(result)
    cam = scene.camera
    ground = ground_sampler(terrain.grid, terrain.heights_m)
    grid = terrain.grid
    t0 = time.perf_counter()
    rules = [category_rule(inst.category, overrides) for inst in instances]
    windows = _windows(scene, instances, rules, terrain.depth_m, opts)
    boxes = _fit_boxes(windows, rules, cam, ground, opts)
    trees = _fit_trees(windows, rules, cam, ground, opts)
    hidden_base: list[bool] = []  # per tree in result.trees
    counts: dict[str, int] = {}
    for k, (inst, rule, w) in enumerate(zip(instances, rules, windows)):
        kind = rule["kind"]
        if kind in ("skip", "detail"):
            counts[kind] = counts.get(kind, 0) + 1
            continue
        if w is None:
            result.warnings.append(Problem("S2S-W104", f"instance {inst.id} ({inst.category}) is too small to place",
                                           file="objects.json", actual=inst.area_px, expected=f">= {opts.min_mask_px} px"))
            continue
        if kind == "tree":
            placed, what = _place_tree(k, inst, rule, w, trees, cam, ground, grid, store, result, hidden_base), "tree"
        else:
            prefab = _place_prefab(inst, rule, w, boxes[k], cam, ground, grid, terrain, store, user_assets, opts)
            placed, what = prefab is not None, rule.get("archetype", "prop")
            if placed:
                result.prefabs.append(prefab)
        if not placed:
            result.warnings.append(Problem("S2S-W104", f"instance {inst.id} ({inst.category}): no ground under it", file="objects.json"))
            continue
        counts[what] = counts.get(what, 0) + 1
    _complete_hidden_crowns(result.trees, hidden_base)
    result.timings_s["objects"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    result.details = detail_layers(terrain, scene.seed, store, result)
    result.timings_s["details"] = time.perf_counter() - t0
    result.report = {"placed": counts, "instances": len(instances)}
    return result


def prefab_asset(store: AssetStore, user_assets: list[AssetEntry], category: str, archetype: str,
                 w: float, d: float, h: float, wall_c, roof_c) -> tuple[str, tuple[float, float, float]] | None:
    """The asset id and scale of a prefab of footprint w x d and height h (m): the
    user's library first, else the procedural archetype; None for a bridge without a
    user asset (its deck depends on the water it spans, which the caller knows)."""
    match = pick_asset(user_assets, category, w, d, h, wall_c) if user_assets else None
    if match is not None:
        size = np.maximum(np.array(match.bounds_max_m) - np.array(match.bounds_min_m), 1e-6)
        asset_id = store.add(match.data, match.id, category, match.bounds_min_m, match.bounds_max_m)
        return asset_id, (w / size[0], h / size[1], d / size[2])
    if archetype == "building":
        glb = procedural.building(w, d, h, wall_c, roof_c, "flat" if h > BUILDING_FLAT_ROOF_ASPECT * max(w, d) else "gabled")
        return store.add(glb, "building", "building", (-w / 2, 0, -d / 2), (w / 2, h, d / 2)), (1.0, 1.0, 1.0)
    if archetype == "bridge":
        return None
    glb = procedural.rock() if archetype == "rock" else procedural.prop(archetype)
    asset_id = store.add(glb, archetype, archetype, (-0.5, 0, -0.5), (0.5, 1.0, 0.5))
    return asset_id, ((w, h, d) if archetype != "rock" else (w, h / 0.7, d))


def _foot_hidden(mask: np.ndarray, union: np.ndarray) -> bool:
    """Whether another instance's pixels lie just below the mask's lowest row (H, W
    windows): the tree's foot is then behind that object."""
    rows = np.flatnonzero(mask.any(axis=1))
    below = min(int(rows[-1]) + 1, mask.shape[0] - 1)
    return bool((union[below] & ~mask[below] & ndimage.binary_dilation(mask[rows[-1]], iterations=TREE_FOOT_HIDDEN_DILATE_PX)).any())


def _complete_hidden_crowns(trees: list[TreeInstance], hidden_base: list[bool]) -> None:
    """Trees whose base is hidden (in a grove, behind the tree in front) are read
    too small; give them at least the median size of the fully seen trees of their
    species: a grove's hidden crowns are like its visible ones."""
    for species in {t.prototype for t in trees}:
        seen = [t for t, hidden in zip(trees, hidden_base) if t.prototype == species and not hidden]
        if len(seen) < HIDDEN_CROWN_MIN_SEEN:
            continue
        width = float(np.median([t.width_scale for t in seen]))
        height = float(np.median([t.height_scale for t in seen]))
        for k, (t, hidden) in enumerate(zip(trees, hidden_base)):
            if hidden and t.prototype == species:
                trees[k] = replace(t, width_scale=max(t.width_scale, width), height_scale=max(t.height_scale, height))


def _inside(grid, x: float, z: float) -> bool:
    return grid.x0_m <= x <= grid.x0_m + grid.size_x_m and grid.z0_m <= z <= grid.z0_m + grid.size_z_m


def _deck_from_mask(mask: np.ndarray, origin: tuple[int, int], cam, water: list[WaterBody], clearance: float):
    """A bridge deck's footprint: its pixels (mask: a window of the image whose [0, 0]
    is image pixel origin) unprojected onto the plane of its top (the highest water
    level + clearance + BRIDGE_DECK_TOP_ABOVE_M), fitted with the minimum-area rectangle.
    ((cx, cz), yaw_rad, length along local x, width) or None."""
    if not water:
        return None
    top_y = max(b.level_m for b in water) + clearance + BRIDGE_DECK_TOP_ABOVE_M
    rows, cols = np.nonzero(mask)
    rows, cols = rows + origin[0], cols + origin[1]
    _, y_off = cam.image_offsets_m(cols, rows)
    # The depth along the view at which each pixel's ray reaches y = top_y.
    depth = (top_y - cam.center_m[1] - y_off * cam.up[1]) / cam.forward[1]
    pts = cam.unproject(cols, rows, depth)
    (cx, cz), ang, length, width = min_area_rect(pts[:, [0, 2]])
    s = cam.pixel_size_m  # cell-center extents are one pixel short
    return (cx, cz), -ang, length + s, width + s  # Unity yaw: local x -> (cos yaw, -sin yaw)


def _span_water(center, yaw, w, d, water: list[WaterBody], ground, clearance: float):
    """Extend a bridge along its longer axis until both ends stand on dry land."""
    if d > w:  # make local x the long axis
        w, d, yaw = d, w, yaw + math.pi / 2
    ax = np.array([math.cos(yaw), -math.sin(yaw)])
    c = np.array(center, float)
    levels = [b.level_m for b in water]

    def wet(p) -> bool:
        return bool(levels) and float(ground(np.array([p[0]]), np.array([p[1]]))[0]) < max(levels) + BRIDGE_WET_MARGIN_M

    lo, hi = -w / 2, w / 2
    for _ in range(BRIDGE_SPAN_MAX_STEPS):
        grown = False
        if wet(c + ax * lo):
            lo -= BRIDGE_SPAN_STEP_M
            grown = True
        if wet(c + ax * hi):
            hi += BRIDGE_SPAN_STEP_M
            grown = True
        if not grown:
            break
    mid = c + ax * (lo + hi) / 2
    ends = [c + ax * lo, c + ax * hi]
    deck = max([float(ground(np.array([p[0]]), np.array([p[1]]))[0]) for p in ends] + [max(levels, default=-1e9) + clearance])
    return (float(mid[0]), float(mid[1])), yaw, hi - lo, d, deck


def detail_layers(terrain: TerrainResult, seed: int, store: AssetStore, result: ObjectsResult) -> list[DetailLayer]:
    """The detail layers (grass, flowers, pebbles: defaults.DETAIL_RULES) of a
    finished terrain: density maps (D, D) uint8 of instances per cell, D = min(the
    alphamap resolution, DETAIL_MAX_RESOLUTION), from the splat layers' shares,
    blue-noise dithered with `seed`, never where road or riverbed layers carry
    weight. Their billboard textures go into result.blobs and their meshes into
    `store`."""
    t = terrain.terrain
    a = t.alphamap_resolution
    size_d = min(a, DETAIL_MAX_RESOLUTION)
    step = a // size_d
    # Block sums in integers (exact, and a pass over the uint8 splat instead of
    # over a float copy of it 4x its size), then one scale to shares.
    n_layers = t.splat.shape[2]
    acc = np.uint16 if 255 * step * step <= np.iinfo(np.uint16).max else np.uint32
    sums = t.splat.reshape(size_d, step, a, n_layers).sum(axis=1, dtype=acc)
    sums = sums.reshape(size_d, size_d, step, n_layers).sum(axis=2, dtype=acc)
    weights = sums.astype(np.float32) / np.float32(255 * step * step)
    cats = [layer.category for layer in t.layers]
    excluded = sum((weights[:, :, k] for k, c in enumerate(cats) if c in DETAIL_EXCLUDED_CATEGORIES), np.zeros(weights.shape[:2], np.float32))
    cell_m2 = (t.size_m[0] / size_d) * (t.size_m[2] / size_d)
    out = []
    for k, rule in enumerate(DETAIL_RULES):
        w = sum((weights[:, :, i] for i, c in enumerate(cats) if c in rule.on_categories), np.zeros(weights.shape[:2], np.float32))
        if not (w > 0).any():
            continue
        expected = rule.per_m2 * cell_m2 * w * (excluded < DETAIL_EXCLUDED_MAX_SHARE)
        count = np.floor(expected + blue_noise(size_d, seed=seed * 31 + k)).astype(np.int64)
        density = np.clip(count, 0, DETAIL_MAX_PER_CELL).astype(np.uint8)
        if not density.any():
            continue
        layer = DetailLayer(rule.name, rule.on_categories[0], rule.render_mode, density, max_per_cell=DETAIL_MAX_PER_CELL,
                            min_width_m=rule.min_width_m, max_width_m=rule.max_width_m,
                            min_height_m=rule.min_height_m, max_height_m=rule.max_height_m)
        if rule.render_mode == "grass_billboard":
            path = f"textures/detail_{rule.name}.png"
            result.blobs[path] = png_bytes(grass_billboard(rule.name), "RGBA")
            layer.texture = path
            if rule.name == "flowers":
                layer.healthy_color_srgb, layer.dry_color_srgb = DETAIL_FLOWER_COLORS_SRGB
        else:
            layer.asset = store.add(procedural.pebble(), "pebble", "detail", (-0.15, 0, -0.15), (0.15, 0.1, 0.15))
        out.append(layer)
    return out
