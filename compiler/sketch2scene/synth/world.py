"""A random world with ground truth: terrain with hills, a lake, a road, labelled
materials, buildings and trees, as triangle meshes.

Deliberately independent of the compiler's geometry code (camera, heightfield,
water, roads), so tests built on it can catch the compiler's mistakes.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

CLASSES = ["grass", "rock", "sand", "snow", "road", "water"]
CLASS_COLORS = {
    "grass": (0.30, 0.52, 0.20), "rock": (0.50, 0.48, 0.45), "sand": (0.86, 0.78, 0.56),
    "snow": (0.93, 0.95, 0.98), "road": (0.50, 0.42, 0.32), "water": (0.16, 0.38, 0.58),
}


@dataclass
class SynthOptions:
    size_px: int = 512
    elevation_deg: float = 35.264
    azimuth_deg: float = 45.0
    terrain_size_m: float = 200.0
    relief_m: float = 30.0
    grid_resolution: int = 513
    depth_kind: str = "metric"  # or "affine"
    depth_format: str = "exr"  # "exr", "npy" or "png16"
    n_buildings: int = 8
    n_trees: int = 40
    rotated_buildings: bool = True
    water: bool = True
    road: bool = True
    seed: int = 0


@dataclass
class SynthObject:
    id: int
    category: str  # "building" or "tree"
    position_m: tuple[float, float, float]  # base center
    footprint_m: list[tuple[float, float]]  # [x, z] corners (buildings) or crown circle polygon (trees)
    height_m: float
    yaw_rad: float
    size_m: tuple[float, float]  # footprint width along local x, depth along local z
    color: tuple[float, float, float]
    shape: str = ""  # "box", "tree" or "deck" (a bridge: a slab at position y); "" = by category

    def __post_init__(self) -> None:
        if not self.shape:
            self.shape = "tree" if self.category == "tree" else "box"


@dataclass
class World:
    options: SynthOptions
    x0_m: float
    z0_m: float
    heights_m: np.ndarray  # (G, G), row 0 = south
    labels: np.ndarray  # uint8 (G, G) class index
    water_level_m: float | None
    objects: list[SynthObject] = field(default_factory=list)
    features: dict = field(default_factory=dict)  # generator-specific truth (JSON-ready), copied into truth.json

    @property
    def cell_m(self) -> float:
        return self.options.terrain_size_m / (self.heights_m.shape[0] - 1)

    def height_at(self, x, z) -> np.ndarray:
        """Bilinear terrain height at world x, z."""
        g = self.heights_m.shape[0] - 1
        x, z = np.asarray(x, dtype=np.float64), np.asarray(z, dtype=np.float64)
        cols = np.clip((x.reshape(-1) - self.x0_m) / self.cell_m, 0, g)
        rows = np.clip((z.reshape(-1) - self.z0_m) / self.cell_m, 0, g)
        return ndimage.map_coordinates(self.heights_m, [rows, cols], order=1, mode="nearest").reshape(x.shape)

    def label_at(self, x, z) -> np.ndarray:
        g = self.heights_m.shape[0] - 1
        cols = np.clip(np.rint((np.asarray(x) - self.x0_m) / self.cell_m), 0, g).astype(int)
        rows = np.clip(np.rint((np.asarray(z) - self.z0_m) / self.cell_m), 0, g).astype(int)
        return self.labels[rows, cols]


def _fbm(g: int, rng: np.random.Generator) -> np.ndarray:
    out = np.zeros((g, g))
    for octave, sigma in enumerate((g / 6, g / 14, g / 32, g / 70)):
        out += ndimage.gaussian_filter(rng.standard_normal((g, g)), sigma, mode="wrap") * sigma ** 0.9
    out -= out.min()
    return out / max(out.max(), 1e-12)


def make_world(opts: SynthOptions) -> World:
    rng = np.random.default_rng(opts.seed)
    g = opts.grid_resolution
    size = opts.terrain_size_m
    x0 = z0 = -size / 2
    u = np.linspace(0, 1, g)
    zz, xx = np.meshgrid(u, u, indexing="ij")
    h = 0.55 * _fbm(g, rng)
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
