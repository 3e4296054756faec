"""A random world with ground truth (the gentle generator): terrain with hills, a
lake, a road, labelled materials, buildings and trees, as a `world.model.World`.

Deliberately independent of the compiler's geometry code (camera, heightfield,
water, roads), so tests built on it can catch the compiler's mistakes.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from ..world.model import CLASS_COLORS, CLASSES, World, WorldObject, fbm  # noqa: F401  (re-exported)

SynthObject = WorldObject  # the name the generators use


@dataclass
class SynthOptions:
    """Options of the gentle generator (make_world) and its scene folder
    (synth.render.synthesize): a valley with one lake, one road across, houses
    and trees, seen by the isometric camera of scene format v1."""

    size_px: int = 512  # width of the rendered image (the height follows the framed view)
    elevation_deg: float = 35.264  # camera elevation below the horizon
    azimuth_deg: float = 45.0  # camera heading about +Y, from +z toward +x
    terrain_size_m: float = 200.0  # side of the square terrain
    relief_m: float = 30.0  # height range of the hills before the lake is pressed in
    grid_resolution: int = 513  # height samples a side
    depth_kind: str = "metric"  # or "affine": depth stored as a * metric + b (truth keeps a, b)
    depth_format: str = "exr"  # "exr", "npy" or "png16"
    n_buildings: int = 8  # placed when free ground allows (fewer on a crowded map)
    n_trees: int = 40  # placed likewise
    rotated_buildings: bool = True  # yaw uniform in [-45, 45) degrees; False: axis-aligned
    water: bool = True  # a lake
    road: bool = True  # a level road from the west border to the east one
    seed: int = 0  # every random draw of the world


def make_world(opts: SynthOptions) -> World:
    """The gentle world of opts.seed: fBm hills (heights float64 (G, G) m, G =
    opts.grid_resolution, row 0 = south), the largest basin below the 10% height
    quantile as the one lake, a level road across, classes by slope, height and
    shore, then buildings and trees on free grass or sand (no two overlap)."""
    rng = np.random.default_rng(opts.seed)
    g = opts.grid_resolution
    size = opts.terrain_size_m
    x0 = z0 = -size / 2
    u = np.linspace(0, 1, g)
    zz, xx = np.meshgrid(u, u, indexing="ij")
    h = 0.55 * fbm(g, rng)
    for _ in range(4):  # a few broad hills
        cx, cz, r = rng.uniform(0.15, 0.85), rng.uniform(0.15, 0.85), rng.uniform(0.10, 0.22)
        h += rng.uniform(0.3, 0.7) * np.exp(-((xx - cx) ** 2 + (zz - cz) ** 2) / (2 * r * r))
    h = (h - h.min()) / max(np.ptp(h), 1e-12) * opts.relief_m
    level = None
    water = np.zeros((g, g), bool)
    if opts.water:
        # A lake basin pressed into one quadrant, filled to a level.
        cx, cz = rng.uniform(0.25, 0.75), rng.uniform(0.25, 0.75)
        basin = np.exp(-((xx - cx) ** 2 + (zz - cz) ** 2) / (2 * 0.09 ** 2))
        h = h - basin * opts.relief_m * 0.6
        h -= h.min()
        level = float(np.quantile(h, 0.10))
        water = h < level
        lab, n = ndimage.label(water)
        if n > 1:  # keep the largest lake only; the rest is dry ground
            sizes = ndimage.sum_labels(np.ones_like(lab), lab, np.arange(1, n + 1))
            water = lab == (1 + int(np.argmax(sizes)))
            h = np.where((h < level) & ~water, level + 0.3, h)
    road = np.zeros((g, g), bool)
    if opts.road:
        phase, amp = rng.uniform(0, 2 * np.pi), rng.uniform(0.1, 0.2)
        center_z = 0.5 + amp * np.sin(2 * np.pi * 0.8 * u + phase)  # z of the road per column x
        width = 6.0 / size
        road = np.abs(zz - center_z[None, :]) < width / 2
        road &= ~ndimage.binary_dilation(water, iterations=3)
        # The road is level across: each column takes the height of the road's
        # centerline there (smoothed along the road), blended into the verges.
        rows_c = np.clip(np.rint(center_z * (g - 1)).astype(int), 0, g - 1)
        profile = ndimage.gaussian_filter1d(h[rows_c, np.arange(g)], 8, mode="nearest")
        dist = np.abs(zz - center_z[None, :]) * size  # meters from the centerline
        blend = np.clip(1.0 - (dist - 3.0) / 3.0, 0.0, 1.0)
        blend = blend * blend * (3 - 2 * blend)
        blend[~ndimage.binary_dilation(road, iterations=8)] = 0.0
        h = h * (1 - blend) + profile[None, :] * blend
    gz, gx = np.gradient(h, size / (g - 1))
    slope = np.hypot(gx, gz)
    labels = np.zeros((g, g), np.uint8)  # grass
    labels[slope > 0.55] = CLASSES.index("rock")
    labels[h > np.quantile(h, 0.92)] = CLASSES.index("snow")
    if level is not None:
        labels[(h < level + 1.2) & ~water] = CLASSES.index("sand")
        labels[water] = CLASSES.index("water")
    labels[road] = CLASSES.index("road")
    world = World(opts, x0, z0, h, labels, level)
    _place_objects(world, rng)
    return world


def _place_objects(world: World, rng: np.random.Generator) -> None:
    opts = world.options
    size = opts.terrain_size_m
    taken: list[tuple[float, float, float]] = []  # (x, z, radius)
    allowed = {CLASSES.index("grass"), CLASSES.index("sand")}

    def free(x: float, z: float, radius: float) -> bool:
        if any(np.hypot(x - a, z - b) < radius + r + 1.0 for a, b, r in taken):
            return False
        ring = np.linspace(0, 2 * np.pi, 12, endpoint=False)
        xs = np.concatenate([[x], x + radius * np.cos(ring)])
        zs = np.concatenate([[z], z + radius * np.sin(ring)])
        return bool(np.isin(world.label_at(xs, zs), list(allowed)).all())

    margin = 0.12 * size
    for _ in range(opts.n_buildings * 40):
        if sum(o.category == "building" for o in world.objects) >= opts.n_buildings:
            break
        w, d = rng.uniform(7, 16), rng.uniform(6, 12)
        x, z = rng.uniform(world.x0_m + margin, world.x0_m + size - margin), rng.uniform(world.z0_m + margin, world.z0_m + size - margin)
        radius = 0.5 * np.hypot(w, d)
        if not free(x, z, radius):
            continue
        yaw = float(rng.uniform(-np.pi / 4, np.pi / 4)) if opts.rotated_buildings else 0.0
        c, s = np.cos(yaw), np.sin(yaw)
        # Unity yaw about +Y: local x axis -> (cos, -sin) in (x, z).
        corners = [(x + c * dx + s * dz, z - s * dx + c * dz) for dx, dz in ((-w / 2, -d / 2), (w / 2, -d / 2), (w / 2, d / 2), (-w / 2, d / 2))]
        base = float(world.height_at(*np.array(corners).T).min())
        height = float(rng.uniform(5, 14))
        color = tuple(float(v) for v in rng.uniform(0.45, 0.9, 3))
        world.objects.append(SynthObject(len(world.objects) + 1, "building", (x, base, z), corners, height, yaw, (w, d), color))
        taken.append((x, z, radius))
    for _ in range(opts.n_trees * 30):
        if sum(o.category == "tree" for o in world.objects) >= opts.n_trees:
            break
        x, z = rng.uniform(world.x0_m + 8, world.x0_m + size - 8), rng.uniform(world.z0_m + 8, world.z0_m + size - 8)
        crown = float(rng.uniform(1.8, 3.2))
        if not free(x, z, crown):
            continue
        base = float(world.height_at(x, z))
        height = float(rng.uniform(6, 11))
        ring = np.linspace(0, 2 * np.pi, 16, endpoint=False)
        world.objects.append(SynthObject(len(world.objects) + 1, "tree", (x, base, z),
                                         [(x + crown * np.cos(t), z + crown * np.sin(t)) for t in ring], height, 0.0,
                                         (2 * crown, 2 * crown), (0.15, float(rng.uniform(0.35, 0.5)), 0.12)))
        taken.append((x, z, crown))
