"""Ground layout -> a world that follows the sketch (the synthetic-world model, so
the same renderer draws its concept image and the normal compiler compiles it).

What is drawn is kept: water is carved where drawn (a river follows its stroke, a
lake fills its blob, all at one level with banks rising beside them), roads are
flattened where drawn, a road that crosses water gets a bridge, buildings stand
where drawn (one per blob, large blobs split into lots), trees cover what is drawn.
What is not drawn is invented, as the paper asks of its ControlNet: natural relief
everywhere, roads linking the buildings when no road is drawn, vegetation on open
land when no tree is drawn. Everything random comes from one seeded generator.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from ..defaults import DEFAULT_STYLE, STYLE_PRESETS, SketchOptions, StylePreset
from ..errors import Problem
from ..geometry.planar import min_area_rect
from ..synth.world import CLASSES, SynthObject, SynthOptions, World, _fbm
from .legend import ROLE_BRIDGE, ROLE_GROUND, ROLE_PREFAB, ROLE_ROAD, ROLE_TREE, ROLE_WATER, category_role
from .warp import GroundLayout

WATER_LEVEL_M = 2.0


def pick_style(prompt: str) -> StylePreset:
    """The first preset whose keyword appears in the prompt; temperate otherwise."""
    words = set("".join(ch if ch.isalnum() else " " for ch in prompt.lower()).split())
    for preset in STYLE_PRESETS:
        if words & set(preset.keywords):
            return preset
    return next(p for p in STYLE_PRESETS if p.name == DEFAULT_STYLE)


@dataclass
class SketchWorld:
    world: World
    style: StylePreset
    intent: dict[str, np.ndarray]  # role -> bool (G, G): what the world was asked to hold (for fidelity)
    invented: list[str] = field(default_factory=list)  # what was added in blank regions
    counts: dict[str, int] = field(default_factory=dict)
    warnings: list[Problem] = field(default_factory=list)


def _disk(radius_cells: float) -> np.ndarray:
    r = max(1, int(math.ceil(radius_cells)))
    yy, xx = np.mgrid[-r:r + 1, -r:r + 1]
    return xx * xx + yy * yy <= radius_cells * radius_cells + 0.5


def _smoothstep(t: np.ndarray) -> np.ndarray:
    t = np.clip(t, 0.0, 1.0)
    return t * t * (3 - 2 * t)


def _role_masks(layout: GroundLayout) -> dict[str, list[tuple[str, np.ndarray]]]:
    out: dict[str, list[tuple[str, np.ndarray]]] = {}
    for k, cat in enumerate(layout.categories):
        out.setdefault(category_role(cat) or "", []).append((cat, layout.masks[k]))
    return out


def _union(entries, shape) -> np.ndarray:
    m = np.zeros(shape, bool)
    for _, mask in entries:
        m |= mask
    return m


def _drop_small(mask: np.ndarray, min_cells: int) -> tuple[np.ndarray, int]:
    lab, n = ndimage.label(mask, structure=np.ones((3, 3)))
    if n == 0:
        return mask, 0
    sizes = ndimage.sum_labels(np.ones_like(lab), lab, np.arange(1, n + 1))
    keep = np.concatenate([[False], sizes >= min_cells])
    return keep[lab], int((sizes < min_cells).sum())


@dataclass
class _Lot:
    category: str
    center: tuple[float, float]
    angle_rad: float  # first axis from +x toward +z
    length_m: float
    width_m: float

    def corners(self) -> list[tuple[float, float]]:
        ax = np.array([math.cos(self.angle_rad), math.sin(self.angle_rad)])
        pe = np.array([-ax[1], ax[0]])
        c = np.array(self.center)
        return [tuple(map(float, c + ax * sa * self.length_m / 2 + pe * sb * self.width_m / 2))
                for sa, sb in ((-1, -1), (1, -1), (1, 1), (-1, 1))]


def _moment_extent(v: np.ndarray) -> tuple[float, float]:
    """(center, length) of the segment with the same mean and variance as the
    samples: exact for a filled rectangle's projection, robust to wobbly edges."""
    return float(v.mean()), float(math.sqrt(12.0 * v.var()))


def _blob_lots(category: str, pts: np.ndarray, opts: SketchOptions, cell_m: float) -> list[_Lot]:
    """Lots of one building blob (cell-center points (N, 2), meters): oriented like the
    blob's minimum-area rectangle, sized by moments (a hand-drawn quad's wobble does
    not inflate it), split into a grid of lots when large; each lot fits the blob's
    points inside it."""
    _, ang, _, _ = min_area_rect(pts)
    ax = np.array([math.cos(ang), math.sin(ang)])
    pe = np.array([-ax[1], ax[0]])
    a, b = pts @ ax, pts @ pe
    (ca, length), (cb, width) = _moment_extent(a), _moment_extent(b)
    n_a = 1 if length <= opts.building_max_side_m else int(math.ceil(length / opts.building_lot_m))
    n_b = 1 if width <= opts.building_max_side_m else int(math.ceil(width / opts.building_lot_m))
    ea = np.linspace(ca - length / 2, ca + length / 2, n_a + 1)
    eb = np.linspace(cb - width / 2, cb + width / 2, n_b + 1)
    ea[0], ea[-1], eb[0], eb[-1] = -np.inf, np.inf, -np.inf, np.inf
    gap = opts.building_gap_m if n_a * n_b > 1 else 0.0
    lots = []
    for i in range(n_a):
        for j in range(n_b):
            inside = (a >= ea[i]) & (a < ea[i + 1]) & (b >= eb[j]) & (b < eb[j + 1])
            lot_area = (length / n_a) * (width / n_b)
            if inside.sum() * cell_m * cell_m < 0.4 * lot_area or inside.sum() < 4:
                continue  # mostly empty corner of an L- or U-shaped blob
            if n_a * n_b == 1:
                (la, l_len), (lb, l_wid) = (ca, length), (cb, width)
            else:  # a lot cut from the blob: its extent is its cell of the grid, clipped to the points
                lo_a, hi_a = max(ea[i], a[inside].min() - cell_m / 2), min(ea[i + 1], a[inside].max() + cell_m / 2)
                lo_b, hi_b = max(eb[j], b[inside].min() - cell_m / 2), min(eb[j + 1], b[inside].max() + cell_m / 2)
                lo_a += gap / 2 if i > 0 else 0.0
                hi_a -= gap / 2 if i < n_a - 1 else 0.0
                lo_b += gap / 2 if j > 0 else 0.0
                hi_b -= gap / 2 if j < n_b - 1 else 0.0
                la, l_len, lb, l_wid = (lo_a + hi_a) / 2, hi_a - lo_a, (lo_b + hi_b) / 2, hi_b - lo_b
            c = ax * la + pe * lb
            lots.append(_Lot(category, (float(c[0]), float(c[1])), ang, max(l_len, 3.0), max(l_wid, 3.0)))
    return lots


def _rasterize_rects(lots: list[_Lot], xx: np.ndarray, zz: np.ndarray, grow_m: float = 0.0) -> np.ndarray:
    out = np.zeros(xx.shape, bool)
    for lot in lots:
        ax = np.array([math.cos(lot.angle_rad), math.sin(lot.angle_rad)])
        dx, dz = xx - lot.center[0], zz - lot.center[1]
        a = dx * ax[0] + dz * ax[1]
        b = -dx * ax[1] + dz * ax[0]
        out |= (np.abs(a) <= lot.length_m / 2 + grow_m) & (np.abs(b) <= lot.width_m / 2 + grow_m)
    return out


def _route_roads(lots: list[_Lot], water: np.ndarray, slope: np.ndarray, blocked: np.ndarray, layout: GroundLayout) -> list[np.ndarray]:
    """Paths (K, 2) of (row, col) that join every lot into one network (Prim's
    order: each next-nearest lot is routed to the nearest point of the network so
    far), on a cost grid where steep ground and water are dear and buildings
    impassable. Each path starts just outside its lot, on the side facing the target."""
    from skimage.graph import route_through_array

    g = water.shape[0]
    step = 2 if g > 300 else 1  # route on a coarser grid: roads are meters wide
    cost = 1.0 + 8.0 * np.clip(slope, 0, 2) ** 2 + 25.0 * water
    cost = np.where(blocked, 1e4, cost)[::step, ::step]
    gc = cost.shape[0]

    def to_rc(p) -> tuple[int, int]:
        r = int(np.clip(round((p[1] - layout.z0_m) / layout.cell_m), 0, g - 1)) // step
        c = int(np.clip(round((p[0] - layout.x0_m) / layout.cell_m), 0, g - 1)) // step
        return min(r, gc - 1), min(c, gc - 1)

    def door(lot: _Lot, toward: np.ndarray) -> np.ndarray:
        c = np.array(lot.center)
        d = toward - c
        d = d / max(float(np.linalg.norm(d)), 1e-9)
        return c + d * (0.5 * math.hypot(lot.length_m, lot.width_m) + 3.0)

    centers = np.array([lot.center for lot in lots])
    first = int(np.argmin(np.linalg.norm(centers - centers.mean(axis=0), axis=1)))
    joined = [first]
    network: list[np.ndarray] = []  # world (x, z) points of the roads so far
    paths = []
    while len(joined) < len(lots):
        rest = [k for k in range(len(lots)) if k not in joined]
        dist = np.linalg.norm(centers[rest][:, None] - centers[joined][None], axis=-1)
        k = rest[int(np.argmin(dist.min(axis=1)))]
        if network:
            pts = np.concatenate(network)
            target = pts[int(np.argmin(np.linalg.norm(pts - centers[k], axis=1)))]
        else:
            target = door(lots[first], centers[k])
        start = door(lots[k], target)
        path, _ = route_through_array(cost, to_rc(start), to_rc(target), fully_connected=True, geometric=True)
        path = np.array(path) * step
        paths.append(path)
        network.append(np.stack([layout.x0_m + path[:, 1] * layout.cell_m, layout.z0_m + path[:, 0] * layout.cell_m], -1))
        joined.append(k)
    return paths


def _jittered_points(mask: np.ndarray, spacing_cells: float, rng: np.random.Generator) -> np.ndarray:
    """(N, 2) continuous (row, col) positions inside mask: a jittered grid, evenly
    spread like Poisson-disk samples."""
    g0, g1 = mask.shape
    rows = np.arange(spacing_cells / 2, g0, spacing_cells)
    cols = np.arange(spacing_cells / 2, g1, spacing_cells)
    rr, cc = np.meshgrid(rows, cols, indexing="ij")
    pts = np.stack([rr.ravel(), cc.ravel()], axis=-1)
    pts = pts + rng.uniform(-0.3, 0.3, pts.shape) * spacing_cells
    pts = np.clip(pts, 0, np.array([g0 - 1, g1 - 1]))
    ri = np.rint(pts).astype(int)
    return pts[mask[ri[:, 0], ri[:, 1]]]


def build_world(layout: GroundLayout, opts: SketchOptions) -> SketchWorld:
    """The world for a ground layout. Same layout, options and seed: same world."""
    rng = np.random.default_rng(opts.seed)
    style = pick_style(opts.prompt)
    g = layout.resolution
    cell = layout.cell_m
    xx, zz = layout.cell_centers()
    roles = _role_masks(layout)
    shape = (g, g)
    warnings: list[Problem] = []
    min_cells = max(1, int(round(opts.min_blob_m2 / (cell * cell))))

    def cleaned(role: str) -> np.ndarray:
        m, dropped = _drop_small(_union(roles.get(role, []), shape), min_cells)
        if dropped:
            warnings.append(Problem("S2S-W121", f"{dropped} {role} stroke(s) smaller than {opts.min_blob_m2} m^2 ignored",
                                    actual=dropped))
        return m

    water_drawn = cleaned(ROLE_WATER)
    road_drawn = cleaned(ROLE_ROAD)
    bridge_drawn = cleaned(ROLE_BRIDGE)
    # A road drawn across water, or a bridge drawn over it, spans a gap in the water:
    # closing the water fills the gap, and the water continues under the bridge.
    closed = ndimage.binary_closing(water_drawn, structure=_disk(8.0 / cell), border_value=0) if water_drawn.any() else water_drawn
    bridge = bridge_drawn | (road_drawn & closed & ~water_drawn)
    water = water_drawn | (bridge & closed)
    road = road_drawn & ~water

    # --- relief: natural fBm everywhere, banks falling to the water, beds below it
    # Broad, walkable relief: the synthetic world's fBm without its finest octaves.
    relief = ndimage.gaussian_filter(_fbm(g, rng), g / 50.0, mode="nearest")
    relief = (relief - relief.min()) / max(float(np.ptp(relief)), 1e-9) * style.relief_m
    level = WATER_LEVEL_M
    if water.any():
        d_out = ndimage.distance_transform_edt(~water) * cell
        d_in = ndimage.distance_transform_edt(water) * cell
        bank = _smoothstep(d_out / opts.bank_width_m)
        heights = level + opts.shore_rise_m + relief * bank + 1.5 * _smoothstep(d_out / 12.0)
        bed = level - 0.4 - (opts.water_depth_m - 0.4) * _smoothstep(d_in / 8.0)
        heights = np.where(water, bed, heights)
    else:
        heights = level + opts.shore_rise_m + relief
        d_out = np.full(shape, np.inf)

    # --- buildings: one lot per blob, big blobs split
    lots: list[_Lot] = []
    for cat, mask in roles.get(ROLE_PREFAB, []):
        mask, dropped = _drop_small(mask & ~water, min_cells)
        lab, n = ndimage.label(mask, structure=np.ones((3, 3)))
        for k, sl in enumerate(ndimage.find_objects(lab), start=1):
            rr, cc = np.nonzero(lab[sl] == k)
            pts = np.stack([xx[sl][rr, cc], zz[sl][rr, cc]], axis=-1)
            lots += _blob_lots(cat, pts, opts, cell)
    lot_mask = _rasterize_rects(lots, xx, zz)

    # --- roads: drawn, or invented to link the buildings
    invented = []
    gz, gx = np.gradient(heights, cell)
    if not road.any() and not bridge.any() and len(lots) >= 2:
        road_paths = _route_roads(lots, water, np.hypot(gx, gz), _rasterize_rects(lots, xx, zz, 1.0), layout)
        centerline = np.zeros(shape, bool)
        for p in road_paths:
            centerline[p[:, 0], p[:, 1]] = True
        width = ndimage.distance_transform_edt(~centerline) * cell <= opts.road_width_m / 2
        width &= ~_rasterize_rects(lots, xx, zz, 0.5)
        bridge = width & water
        road = width & ~water
        invented.append("roads")
    road &= ~lot_mask

    # --- roads level across, smooth along; never below the water
    if road.any():
        sigma = 4.0 / cell
        wsum = ndimage.gaussian_filter(road.astype(np.float64), sigma)
        profile = ndimage.gaussian_filter(np.where(road, heights, 0.0), sigma) / np.maximum(wsum, 1e-9)
        d_road = ndimage.distance_transform_edt(~road) * cell
        near = ndimage.distance_transform_edt(~road, return_indices=True)[1]
        profile_near = profile[near[0], near[1]]
        blend = 1.0 - _smoothstep(d_road / 4.0)
        heights = np.where(water, heights, heights * (1 - blend) + np.maximum(profile_near, level + opts.shore_rise_m) * blend)

    # --- lots: level platforms, blended into the ground around
    objects: list[SynthObject] = []
    for lot in lots:
        foot = _rasterize_rects([lot], xx, zz, 1.0)
        if not foot.any():
            continue
        base = float(np.median(heights[foot]))
        d_lot = ndimage.distance_transform_edt(~foot) * cell
        blend = 1.0 - _smoothstep(d_lot / 4.0)
        heights = np.where(water, heights, heights * (1 - blend) + base * blend)
    for lot in lots:
        h_m = float(rng.uniform(*opts.building_height_m))
        corners = lot.corners()
        base = float(min(_height_at(heights, layout, *c) for c in corners))
        color = tuple(float(v) for v in rng.uniform(0.5, 0.92, 3))
        yaw = -lot.angle_rad  # Unity yaw: local x -> (cos yaw, -sin yaw) in (x, z)
        objects.append(SynthObject(len(objects) + 1, lot.category, (lot.center[0], base, lot.center[1]), corners, h_m,
                                   yaw, (lot.length_m, lot.width_m), color, shape="box"))

    # --- bridges over the water they cross
    bridge_lab, n_bridges = ndimage.label(bridge & water, structure=np.ones((3, 3)))
    for k, sl in enumerate(ndimage.find_objects(bridge_lab), start=1):
        rr, cc = np.nonzero(bridge_lab[sl] == k)
        if len(rr) < min_cells:
            continue
        pts = np.stack([xx[sl][rr, cc], zz[sl][rr, cc]], axis=-1)
        (cx, cz), ang, length, width = min_area_rect(pts)
        ax = np.array([math.cos(ang), math.sin(ang)])
        pe = np.array([-ax[1], ax[0]])
        # Span along the axis whose two ends are dry; the other axis is the deck width.
        def wet_ends(v, half):
            return sum(bool(_sample(water, layout, *(np.array([cx, cz]) + v * s * (half + 2.0)))) for s in (-1, 1))
        if wet_ends(pe, width / 2) < wet_ends(ax, length / 2):
            ang, length, width = ang + math.pi / 2, width, length
        length, width = max(length + 4.0, width + 1.0), max(width, 4.0)
        yaw = -ang
        corners = _Lot("bridge", (cx, cz), ang, length, width).corners()
        objects.append(SynthObject(len(objects) + 1, "bridge", (cx, level + opts.bridge_clearance_m, cz), corners, 0.8,
                                   yaw, (length, width), (0.55, 0.4, 0.28), shape="deck"))

    # --- ground materials
    gz, gx = np.gradient(heights, cell)
    slope = np.hypot(gx, gz)
    labels = np.full(shape, CLASSES.index(style.ground_class), np.uint8)
    labels[slope > style.rock_slope] = CLASSES.index("rock")
    if style.snow_above_quantile is not None:
        labels[heights > np.quantile(heights, style.snow_above_quantile)] = CLASSES.index("snow")
    if style.beach_width_m > 0 and water.any():
        labels[(d_out <= style.beach_width_m) & ~water] = CLASSES.index("sand")
    for cat, mask in roles.get(ROLE_GROUND, []):
        cls = cat if cat in CLASSES else {"beach": "sand", "ice": "snow", "dirt": "sand", "gravel": "rock"}.get(cat, "grass")
        labels[mask & ~water] = CLASSES.index(cls)
    labels[road] = CLASSES.index("road")
    labels[water] = CLASSES.index("water")

    # --- trees: cover what is drawn; invent groves on open land when none is drawn
    tree_entries = roles.get(ROLE_TREE, [])
    occupied = _rasterize_rects(lots, xx, zz, 2.0) | ndimage.binary_dilation(road | water, _disk(2.0 / cell))
    tree_pts: list[tuple[np.ndarray, str]] = []
    for cat, mask in tree_entries:
        mask, _ = _drop_small(mask, min_cells)
        inner = ndimage.binary_erosion(mask, _disk(1.0 / cell)) | (mask & (ndimage.distance_transform_edt(mask) * cell > 0.5))
        pts = _jittered_points(inner & ~occupied, opts.tree_spacing_m / cell, rng)
        tree_pts.append((pts, style.tree_category if cat == "tree" else cat))
    tree_drawn = _union(tree_entries, shape)
    if not tree_drawn.any() and style.open_land_trees_per_ha > 0:
        groves = _fbm(g, rng) > 0.6  # clustered, not sprinkled
        open_land = ~occupied & (slope < 0.5) & (labels != CLASSES.index("rock"))
        spacing = opts.tree_spacing_m * 1.3 / cell
        pts = _jittered_points(groves & open_land, spacing, rng)
        per_cell_area = (spacing * cell) ** 2 / 1e4  # hectares per candidate
        keep = rng.uniform(size=len(pts)) < min(1.0, style.open_land_trees_per_ha * per_cell_area * 4)
        tree_pts.append((pts[keep], style.tree_category))
        if keep.any():
            invented.append("trees")
    for pts, cat in tree_pts:
        for r, c in pts:
            x, z = layout.x0_m + c * cell, layout.z0_m + r * cell
            crown = float(rng.uniform(*opts.tree_crown_m))
            h_m = float(rng.uniform(*opts.tree_height_m))
            ring = np.linspace(0, 2 * np.pi, 16, endpoint=False)
            objects.append(SynthObject(len(objects) + 1, cat, (x, float(_height_at(heights, layout, x, z)), z),
                                       [(x + crown * math.cos(t), z + crown * math.sin(t)) for t in ring], h_m, 0.0,
                                       (2 * crown, 2 * crown), (0.15, float(rng.uniform(0.35, 0.5)), 0.12), shape="tree"))

    synth_opts = SynthOptions(size_px=opts.render_px, elevation_deg=opts.elevation_deg, azimuth_deg=opts.azimuth_deg,
                              terrain_size_m=layout.size_m, relief_m=float(np.ptp(heights)), grid_resolution=g,
                              seed=opts.seed, water=bool(water.any()), road=bool(road.any()))
    world = World(synth_opts, layout.x0_m, layout.z0_m, heights, labels, level if water.any() else None, objects)
    counts = {"buildings": len(lots), "bridges": sum(o.category == "bridge" for o in objects),
              "trees": sum(o.shape == "tree" for o in objects)}
    # What the sketch asks for, as read: a road drawn across water is a bridge over it.
    intent = {"water": water, "road": road_drawn & ~water, "building": _union(roles.get(ROLE_PREFAB, []), shape),
              "tree": tree_drawn}
    return SketchWorld(world, style, intent, invented, counts, warnings)


def _height_at(heights: np.ndarray, layout: GroundLayout, x: float, z: float) -> float:
    g = layout.resolution - 1
    c = np.clip((x - layout.x0_m) / layout.cell_m, 0, g)
    r = np.clip((z - layout.z0_m) / layout.cell_m, 0, g)
    return float(ndimage.map_coordinates(heights, [[r], [c]], order=1, mode="nearest")[0])


def _sample(mask: np.ndarray, layout: GroundLayout, x: float, z: float) -> bool:
    g = layout.resolution - 1
    c = int(np.clip(round((x - layout.x0_m) / layout.cell_m), 0, g))
    r = int(np.clip(round((z - layout.z0_m) / layout.cell_m), 0, g))
    return bool(mask[r, c])
