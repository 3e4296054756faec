"""Ground layout -> a world that follows the sketch (a `world.model.World`: its
heights, classes and objects go straight into the bundle, and the world renderer
draws its concept image).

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
from dataclasses import dataclass, field, replace

import numpy as np
from scipy import ndimage

from ..defaults import (CATEGORY_MAP, DEFAULT_STYLE, RELIEF_LEVELS, RELIEF_MAX_MULTIPLIER, RELIEF_MAX_RELATIVE_GAIN,
                        RELIEF_PASS_CELLS, RELIEF_REFERENCE_SIZE_M, RELIEF_SIZE_EXPONENT, STYLE_NAMES, STYLE_PRESETS,
                        SketchOptions, StylePreset)
from ..errors import Problem, fail
from ..geometry.planar import min_area_rect
from ..world.model import CLASSES, World, WorldObject, WorldOptions, fbm_smooth
from .legend import ROLE_BRIDGE, ROLE_GROUND, ROLE_PREFAB, ROLE_ROAD, ROLE_TREE, ROLE_WATER, category_role
from .warp import GroundLayout



def prompt_words(prompt: str) -> list[str]:
    """The prompt's words: lower case, split at anything not a letter or digit."""
    return "".join(ch if ch.isalnum() else " " for ch in prompt.lower()).split()


def pick_style(prompt: str) -> StylePreset:
    """The first preset (STYLE_PRESETS' priority order) whose name or one of whose
    synonyms is a word of the prompt; the default style when none is."""
    return style_from_prompt(prompt)[0]


def style_from_prompt(prompt: str) -> tuple[StylePreset, str | None]:
    """(preset, the prompt word that chose it, None for the default) by pick_style's rule."""
    words = prompt_words(prompt)
    for preset in STYLE_PRESETS:
        names = {preset.name, *preset.synonyms}
        hit = next((w for w in words if w in names), None)
        if hit is not None:
            return preset, hit
    return next(p for p in STYLE_PRESETS if p.name == DEFAULT_STYLE), None


def resolve_style(style: str, prompt: str) -> tuple[StylePreset, str]:
    """(preset, how it was chosen: "--style", "prompt word 'sea'" or "default"). An
    explicit style must be a preset's name: S2S-E180 lists them."""
    if style:
        for preset in STYLE_PRESETS:
            if preset.name == style.strip().lower():
                return preset, "--style"
        owner = next((p.name for p in STYLE_PRESETS if style.strip().lower() in p.synonyms), None)
        hint = f" ('{style}' is a prompt word of {owner}: --style {owner})" if owner else ""
        raise fail("S2S-E180", f"unknown style {style!r}; valid styles: {', '.join(STYLE_NAMES)}{hint}",
                   actual=style, expected=list(STYLE_NAMES))
    preset, word = style_from_prompt(prompt)
    return preset, (f"prompt word {word!r}" if word else "default")


def style_lines() -> list[str]:
    """One line per preset, in priority order: name, description, prompt words."""
    width = max(len(p.name) for p in STYLE_PRESETS)
    return [f"{p.name:<{width}}  {p.description} (prompt words: {', '.join(p.synonyms)})" for p in STYLE_PRESETS]


def parse_relief(text: str) -> float:
    """A --relief value: a RELIEF_LEVELS name or a multiplier in 0..RELIEF_MAX_MULTIPLIER
    (S2S-E181 otherwise)."""
    key = str(text).strip().lower()
    if key in RELIEF_LEVELS:
        return RELIEF_LEVELS[key]
    try:
        value = float(key)
    except ValueError:
        value = math.nan
    if not (0.0 <= value <= RELIEF_MAX_MULTIPLIER):
        levels = ", ".join(f"{k} ({v:g}x)" for k, v in RELIEF_LEVELS.items())
        raise fail("S2S-E181", f"--relief must be one of {levels} or a multiplier in 0..{RELIEF_MAX_MULTIPLIER:g}, got {text!r}",
                   actual=str(text))
    return value


def relief_range_m(style: StylePreset, size_m: float, multiplier: float = 1.0) -> float:
    """The relief range (m: of the broad relief, before water, roads and lots shape
    it) of a terrain of side size_m: the style's range at the reference side scaled
    by (size / reference)^RELIEF_SIZE_EXPONENT, its share of the side at most
    RELIEF_MAX_RELATIVE_GAIN times the style's at the reference side, times the
    --relief multiplier."""
    ratio = size_m / RELIEF_REFERENCE_SIZE_M
    scaled = style.relief_m * min(ratio ** RELIEF_SIZE_EXPONENT, RELIEF_MAX_RELATIVE_GAIN * ratio)
    return scaled * multiplier


@dataclass
class SketchWorld:
    """The world built from a sketch's ground layout, with what the build knows of
    it: the style it used, the roles it was asked to hold, what it invented in blank
    regions, object counts and warnings."""

    world: World
    style: StylePreset
    intent: dict[str, np.ndarray]  # role -> bool (G, G): what the world was asked to hold (for fidelity)
    invented: list[str] = field(default_factory=list)  # what was added in blank regions
    counts: dict[str, int] = field(default_factory=dict)
    warnings: list[Problem] = field(default_factory=list)
    style_source: str = "default"  # how the style was chosen (resolve_style)


def _disk(radius_cells: float) -> np.ndarray:
    r = max(1, int(math.ceil(radius_cells)))
    yy, xx = np.mgrid[-r:r + 1, -r:r + 1]
    return xx * xx + yy * yy <= radius_cells * radius_cells + 0.5


def _close_disk(mask: np.ndarray, radius_cells: float) -> np.ndarray:
    """binary_closing(mask, _disk(radius_cells), border_value=0), from two exact
    Euclidean distance transforms: a pixel is within the disk of another when their
    integer squared distance is at most radius^2 + 0.5 (_disk's test), so the same
    pixels, at a cost that does not grow with the radius."""
    r2 = radius_cells * radius_cells + 0.5
    dilated = np.rint(ndimage.distance_transform_edt(~mask) ** 2) <= r2
    pad = int(math.ceil(radius_cells)) + 1  # the closing's erosion sees zeros beyond the border
    d = ndimage.distance_transform_edt(np.pad(dilated, pad))[pad:-pad, pad:-pad]
    return np.rint(d * d) > r2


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
        """The lot's four (x, z) corners, meters, counter-clockwise from (-length, -width)."""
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
            if inside.sum() * cell_m * cell_m < opts.building_lot_min_fill * lot_area or inside.sum() < opts.building_lot_min_cells:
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
            lots.append(_Lot(category, (float(c[0]), float(c[1])), ang, max(l_len, opts.building_min_side_m),
                             max(l_wid, opts.building_min_side_m)))
    return lots


def _lot_window(lot: _Lot, xx: np.ndarray, zz: np.ndarray, reach_m: float) -> tuple[slice, slice]:
    """(rows, cols) of the grid cells within reach_m of the lot's center (and one
    cell more): everything a lot's rectangle grown by less than that can touch.
    xx, zz: the layout's regular cell-center grid."""
    if xx.shape[0] < 2 or xx.shape[1] < 2:
        return slice(None), slice(None)
    cell = float(xx[0, 1] - xx[0, 0])
    x0, z0 = float(xx[0, 0]), float(zz[0, 0])
    c0 = int(math.floor((lot.center[0] - reach_m - x0) / cell)) - 1
    c1 = int(math.ceil((lot.center[0] + reach_m - x0) / cell)) + 2
    r0 = int(math.floor((lot.center[1] - reach_m - z0) / cell)) - 1
    r1 = int(math.ceil((lot.center[1] + reach_m - z0) / cell)) + 2
    return slice(max(r0, 0), max(min(r1, xx.shape[0]), 0)), slice(max(c0, 0), max(min(c1, xx.shape[1]), 0))


def _rasterize_rects(lots: list[_Lot], xx: np.ndarray, zz: np.ndarray, grow_m: float = 0.0) -> np.ndarray:
    """Bool (G, G): cells inside any lot's rectangle grown by grow_m (each lot
    evaluated on its own window of the grid)."""
    out = np.zeros(xx.shape, bool)
    for lot in lots:
        win = _lot_window(lot, xx, zz, 0.5 * math.hypot(lot.length_m + 2 * grow_m, lot.width_m + 2 * grow_m))
        ax = np.array([math.cos(lot.angle_rad), math.sin(lot.angle_rad)])
        dx, dz = xx[win] - lot.center[0], zz[win] - lot.center[1]
        a = dx * ax[0] + dz * ax[1]
        b = -dx * ax[1] + dz * ax[0]
        out[win] |= (np.abs(a) <= lot.length_m / 2 + grow_m) & (np.abs(b) <= lot.width_m / 2 + grow_m)
    return out


def _route_roads(lots: list[_Lot], water: np.ndarray, slope: np.ndarray, blocked: np.ndarray, layout: GroundLayout,
                 opts: SketchOptions) -> list[np.ndarray]:
    """Paths (K, 2) of (row, col) that join every lot into one network (Prim's
    order: each next-nearest lot is routed to the nearest point of the network so
    far), on a cost grid where steep ground and water are dear and buildings
    impassable. Each path starts just outside its lot, on the side facing the target."""
    from skimage.graph import route_through_array

    g = water.shape[0]
    step = opts.road_route_step if g > opts.road_route_coarse_above else 1
    cost = 1.0 + opts.road_slope_cost * np.clip(slope, 0, 2) ** 2 + opts.road_water_cost * water
    cost = np.where(blocked, opts.road_lot_cost, cost)[::step, ::step]
    gc = cost.shape[0]

    def to_rc(p) -> tuple[int, int]:
        r = int(np.clip(round((p[1] - layout.z0_m) / layout.cell_m), 0, g - 1)) // step
        c = int(np.clip(round((p[0] - layout.x0_m) / layout.cell_m), 0, g - 1)) // step
        return min(r, gc - 1), min(c, gc - 1)

    def door(lot: _Lot, toward: np.ndarray) -> np.ndarray:
        c = np.array(lot.center)
        d = toward - c
        d = d / max(float(np.linalg.norm(d)), 1e-9)
        return c + d * (0.5 * math.hypot(lot.length_m, lot.width_m) + opts.road_door_m)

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


def _jittered_points(mask: np.ndarray, spacing_cells: float, jitter: float, rng: np.random.Generator) -> np.ndarray:
    """(N, 2) continuous (row, col) positions inside mask: a grid of spacing_cells,
    each point moved by up to jitter times that along each axis, evenly spread like
    Poisson-disk samples."""
    g0, g1 = mask.shape
    rows = np.arange(spacing_cells / 2, g0, spacing_cells)
    cols = np.arange(spacing_cells / 2, g1, spacing_cells)
    rr, cc = np.meshgrid(rows, cols, indexing="ij")
    pts = np.stack([rr.ravel(), cc.ravel()], axis=-1)
    pts = pts + rng.uniform(-jitter, jitter, pts.shape) * spacing_cells
    pts = np.clip(pts, 0, np.array([g0 - 1, g1 - 1]))
    ri = np.rint(pts).astype(int)
    return pts[mask[ri[:, 0], ri[:, 1]]]


@dataclass
class _Grid:
    """The layout's grid and what every step needs of it."""

    layout: GroundLayout
    opts: SketchOptions

    def __post_init__(self) -> None:
        self.cell = self.layout.cell_m
        self.xx, self.zz = self.layout.cell_centers()
        self.shape = (self.layout.resolution,) * 2
        self.min_cells = max(1, int(round(self.opts.min_blob_m2 / (self.cell * self.cell))))


def _beyond_view_source(layout: GroundLayout, water_level_m: float) -> tuple[np.ndarray, np.ndarray] | None:
    """(rows, cols) int (G, G): for each grid cell, the covered cell whose value it
    takes (itself where the sketch covers it); None when it covers everything. A
    cell beyond the drawing takes the drawing's edge pixel it faces: its picture
    position (on level ground at the water's level: iso; the map: top) clamped into
    the picture, so a stroke that leaves the drawing runs on straight out of the
    edge it crosses, and the ground beyond a corner takes the corner's value."""
    seen = layout.seen
    if seen.all() or not seen.any():
        return None
    g, cell = layout.resolution, layout.cell_m
    xx, zz = layout.cell_centers()
    cam = layout.camera
    if cam is None:  # a map padded to a square: its covered cells are a rectangle
        rows, cols = np.nonzero(seen)
        r = np.clip(np.arange(g), rows.min(), rows.max())
        c = np.clip(np.arange(g), cols.min(), cols.max())
        rr, cc = np.repeat(r[:, None], g, axis=1), np.repeat(c[None, :], g, axis=0)
    else:
        c, r, _ = cam.project(np.stack([xx, np.full_like(xx, water_level_m), zz], axis=-1))
        dc = np.clip(c, 0, cam.width_px - 1) - c
        dr = np.clip(r, 0, cam.height_px - 1) - r
        # One column is s along r; one row down on level ground is s / sin(e) toward the camera.
        step = cam.pixel_size_m / math.sin(cam.elevation_rad)
        x = xx + dc * cam.pixel_size_m * cam.right[0] - dr * step * cam.horizontal[0]
        z = zz + dc * cam.pixel_size_m * cam.right[2] - dr * step * cam.horizontal[2]
        cc = np.clip(np.rint((x - layout.x0_m) / cell), 0, g - 1).astype(np.intp)
        rr = np.clip(np.rint((z - layout.z0_m) / cell), 0, g - 1).astype(np.intp)
        # Where that cell is not covered (relief raised it out of the picture beyond
        # the far edge, or it rounds off the footprint's edge), the first covered cell
        # on the way to the view's center. They are few (on the footprint's edge).
        flat = rr * g + cc
        hidden = ~seen.reshape(-1)[flat]
        if hidden.any():
            uniq, inverse = np.unique(flat[hidden], return_inverse=True)
            ur, uc = (uniq // g).astype(np.float64), (uniq % g).astype(np.float64)
            found = np.full(uniq.shape, -1, np.int64)
            mid_r, mid_c = (cam.center_m[2] - layout.z0_m) / cell, (cam.center_m[0] - layout.x0_m) / cell
            norm = np.maximum(np.hypot(mid_r - ur, mid_c - uc), 1e-9)
            toward_r, toward_c = (mid_r - ur) / norm, (mid_c - uc) / norm  # a cell a step
            for step_k in range(1, 2 * g):
                todo = found < 0
                if not todo.any():
                    break
                r_k = np.rint(ur[todo] + step_k * toward_r[todo]).astype(np.int64)
                c_k = np.rint(uc[todo] + step_k * toward_c[todo]).astype(np.int64)
                inside = (r_k >= 0) & (r_k < g) & (c_k >= 0) & (c_k < g)
                hit = np.zeros(r_k.shape, bool)
                hit[inside] = seen[r_k[inside], c_k[inside]]
                idx = np.flatnonzero(todo)
                found[idx[hit]] = r_k[hit] * g + c_k[hit]
                if not inside.any():
                    break
            target = np.where(found >= 0, found, uniq)[inverse]
            flat = flat.copy()
            flat[hidden] = target
            rr, cc = flat // g, flat % g
    return np.where(seen, np.arange(g)[:, None], rr), np.where(seen, np.arange(g)[None, :], cc)


def _continue_beyond_view(grid: _Grid, *masks: np.ndarray) -> list[np.ndarray]:
    """The masks (bool (G, G)) continued over the ground the sketch does not cover
    (_beyond_view_source): a sea, river or road that runs out of the drawing runs on
    to the terrain's edges (a sea is not a pit walled in at the view's edge); one
    that stops inside the drawing stays where it stops."""
    if not any(m.any() for m in masks):
        return list(masks)
    source = _beyond_view_source(grid.layout, grid.opts.water_level_m)
    if source is None:
        return list(masks)
    rr, cc = source
    return [m[rr, cc] for m in masks]


def _water_roads_bridges(roles, grid: _Grid, warnings: list[Problem]):
    """(water_drawn, road_drawn, water, road, bridge), bool (G, G) each. A road drawn
    across water, or a bridge drawn over it, spans a gap in the water: closing the
    water fills the gap, and the water continues under the bridge."""

    def cleaned(role: str) -> np.ndarray:
        m, dropped = _drop_small(_union(roles.get(role, []), grid.shape), grid.min_cells)
        if dropped:
            warnings.append(Problem("S2S-W121", f"{dropped} {role} stroke(s) smaller than {grid.opts.min_blob_m2} m^2 ignored",
                                    actual=dropped))
        return m

    water_drawn, road_drawn, bridge_drawn = cleaned(ROLE_WATER), cleaned(ROLE_ROAD), cleaned(ROLE_BRIDGE)
    water_drawn, road_drawn = _continue_beyond_view(grid, water_drawn, road_drawn)
    closed = _close_disk(water_drawn, grid.opts.water_gap_close_m / grid.cell) if water_drawn.any() else water_drawn
    bridge = bridge_drawn | (road_drawn & closed & ~water_drawn)
    water = water_drawn | (bridge & closed)
    return water_drawn, road_drawn, water, road_drawn & ~water, bridge


_NOISE_CACHE: dict[tuple[int, float, str], tuple[np.ndarray, dict]] = {}


def _broad_noise(g: int, rng: np.random.Generator, blur_div: float) -> np.ndarray:
    """Fractal noise smoothed to walkable relief (a further blur of sigma g / blur_div
    cells), (G, G) float64. Memoised on the generator's state (the iso warp's two
    passes and warm rebuilds draw the same noise): a hit returns the same array and
    leaves rng where drawing it would."""
    key = (g, float(blur_div), repr(rng.bit_generator.state))
    if key not in _NOISE_CACHE:
        noise = fbm_smooth(g, rng, g / blur_div)
        noise.flags.writeable = False
        if len(_NOISE_CACHE) >= 2:
            _NOISE_CACHE.pop(next(iter(_NOISE_CACHE)))
        _NOISE_CACHE[key] = (noise, rng.bit_generator.state)
    noise, after = _NOISE_CACHE[key]
    rng.bit_generator.state = after
    return noise


def _relief(grid: _Grid, water: np.ndarray, style: StylePreset, rng: np.random.Generator,
            noise_step: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """(heights_m, distance to water in m), (G, G): broad walkable fBm (the synthetic
    world's without its finest octaves), banks falling to the water, beds below it.
    noise_step: the grid is every noise_step-th vertex of a finer one, whose noise it takes."""
    opts, g = grid.opts, grid.shape[0]
    relief = _broad_noise((g - 1) * noise_step + 1, rng, opts.relief_blur_div)[::noise_step, ::noise_step]
    range_m = relief_range_m(style, grid.layout.size_m)
    relief = (relief - relief.min()) / max(float(np.ptp(relief)), 1e-9) * (range_m * opts.relief)
    # Banks widen with the size's relief: their slope stays the reference size's.
    bank_width_m = opts.bank_width_m * range_m / style.relief_m
    if not water.any():
        return opts.water_level_m + opts.shore_rise_m + relief, np.full(grid.shape, np.inf)
    d_out = ndimage.distance_transform_edt(~water) * grid.cell
    d_in = ndimage.distance_transform_edt(water) * grid.cell
    bank = _smoothstep(d_out / bank_width_m)
    heights = (opts.water_level_m + opts.shore_rise_m + relief * bank
               + opts.bank_rise_m * _smoothstep(d_out / opts.bank_rise_width_m))
    bed = (opts.water_level_m - opts.bed_shelf_m
           - (opts.water_depth_m - opts.bed_shelf_m) * _smoothstep(d_in / opts.bed_slope_width_m))
    return np.where(water, bed, heights), d_out


def _lots(roles, water: np.ndarray, grid: _Grid) -> list[_Lot]:
    """Building lots: one per blob of each building-like category, big blobs split."""
    lots: list[_Lot] = []
    for cat, mask in roles.get(ROLE_PREFAB, []):
        mask, _ = _drop_small(mask & ~water, grid.min_cells)
        lab, _ = ndimage.label(mask, structure=np.ones((3, 3)))
        for k, sl in enumerate(ndimage.find_objects(lab), start=1):
            rr, cc = np.nonzero(lab[sl] == k)
            pts = np.stack([grid.xx[sl][rr, cc], grid.zz[sl][rr, cc]], axis=-1)
            lots += _blob_lots(cat, pts, grid.opts, grid.cell)
    return lots


def _invent_roads(lots: list[_Lot], water: np.ndarray, heights: np.ndarray, grid: _Grid) -> tuple[np.ndarray, np.ndarray]:
    """(road, bridge) masks of a network joining every lot; bridge where it crosses water."""
    gz, gx = np.gradient(heights, grid.cell)
    opts = grid.opts
    paths = _route_roads(lots, water, np.hypot(gx, gz), _rasterize_rects(lots, grid.xx, grid.zz, opts.road_lot_clearance_m),
                         grid.layout, opts)
    centerline = np.zeros(grid.shape, bool)
    for p in paths:
        centerline[p[:, 0], p[:, 1]] = True
    width = ndimage.distance_transform_edt(~centerline) * grid.cell <= grid.opts.road_width_m / 2
    width &= ~_rasterize_rects(lots, grid.xx, grid.zz, opts.road_lot_margin_m)
    return width & ~water, width & water


def _level_roads(heights: np.ndarray, road: np.ndarray, water: np.ndarray, grid: _Grid) -> np.ndarray:
    """Roads level across and smooth along (a Gaussian profile of sigma
    opts.road_profile_sigma_m), blended into the verges over opts.road_blend_m,
    never below the water."""
    if not road.any():
        return heights
    sigma = grid.opts.road_profile_sigma_m / grid.cell
    wsum = ndimage.gaussian_filter(road.astype(np.float64), sigma)
    profile = ndimage.gaussian_filter(np.where(road, heights, 0.0), sigma) / np.maximum(wsum, 1e-9)
    d_road, near = ndimage.distance_transform_edt(~road, return_indices=True)
    blend = 1.0 - _smoothstep(d_road * grid.cell / grid.opts.road_blend_m)
    floor = grid.opts.water_level_m + grid.opts.shore_rise_m
    return np.where(water, heights, heights * (1 - blend) + np.maximum(profile[near[0], near[1]], floor) * blend)


def _level_lots(heights: np.ndarray, lots: list[_Lot], water: np.ndarray, grid: _Grid) -> np.ndarray:
    """Each lot a level platform at its median ground height, blended over
    opts.lot_blend_m."""
    heights = heights.copy()
    blend_m, grow_m = grid.opts.lot_blend_m, grid.opts.lot_platform_grow_m
    for lot in lots:
        # The blend is exactly 0 beyond blend_m of the footprint: work on its window.
        win = _lot_window(lot, grid.xx, grid.zz,
                          0.5 * math.hypot(lot.length_m + 2 * grow_m, lot.width_m + 2 * grow_m) + blend_m + grid.cell)
        foot = _rasterize_rects([lot], grid.xx[win], grid.zz[win], grow_m)
        if not foot.any():
            continue
        h = heights[win]
        base = float(np.median(h[foot]))
        blend = 1.0 - _smoothstep(ndimage.distance_transform_edt(~foot) * grid.cell / blend_m)
        heights[win] = np.where(water[win], h, h * (1 - blend) + base * blend)
    return heights


def _buildings(lots: list[_Lot], heights: np.ndarray, grid: _Grid, rng: np.random.Generator) -> list[WorldObject]:
    out = []
    for lot in lots:
        h_m = float(rng.uniform(*grid.opts.building_height_m))
        corners = lot.corners()
        base = float(min(_height_at(heights, grid.layout, *c) for c in corners))
        color = tuple(float(v) for v in rng.uniform(*grid.opts.building_color, 3))
        yaw = -lot.angle_rad  # Unity yaw: local x -> (cos yaw, -sin yaw) in (x, z)
        out.append(WorldObject(0, lot.category, (lot.center[0], base, lot.center[1]), corners, h_m, yaw,
                               (lot.length_m, lot.width_m), color, shape="box"))
    return out


def _bridges(bridge: np.ndarray, water: np.ndarray, grid: _Grid) -> list[WorldObject]:
    """A deck per bridge blob over water, spanning along the axis whose two ends are
    dry (the other axis is the deck width), a little longer than the gap."""
    out, opts = [], grid.opts
    lab, _ = ndimage.label(bridge & water, structure=np.ones((3, 3)))
    for k, sl in enumerate(ndimage.find_objects(lab), start=1):
        rr, cc = np.nonzero(lab[sl] == k)
        if len(rr) < grid.min_cells:
            continue
        pts = np.stack([grid.xx[sl][rr, cc], grid.zz[sl][rr, cc]], axis=-1)
        (cx, cz), ang, length, width = min_area_rect(pts)
        ax = np.array([math.cos(ang), math.sin(ang)])
        pe = np.array([-ax[1], ax[0]])

        def wet_ends(v, half):
            return sum(_sample(water, grid.layout, *(np.array([cx, cz]) + v * s * (half + opts.bridge_end_probe_m))) for s in (-1, 1))

        if wet_ends(pe, width / 2) < wet_ends(ax, length / 2):
            ang, length, width = ang + math.pi / 2, width, length
        length, width = max(length + opts.bridge_overhang_m, width + opts.bridge_min_excess_m), max(width, opts.bridge_min_width_m)
        corners = _Lot("bridge", (cx, cz), ang, length, width).corners()
        out.append(WorldObject(0, "bridge", (cx, opts.water_level_m + opts.bridge_clearance_m, cz), corners, opts.bridge_deck_m, -ang,
                               (length, width), tuple(opts.bridge_color), shape="deck"))
    return out


def _ground_labels(heights, water, road, d_out, roles, style: StylePreset, grid: _Grid) -> tuple[np.ndarray, np.ndarray]:
    """(class index (G, G) uint8, slope (G, G)): the style's ground, rock on steep
    slopes, snow caps, beaches, painted terrain classes, roads, water."""
    gz, gx = np.gradient(heights, grid.cell)
    slope = np.hypot(gx, gz)
    labels = np.full(grid.shape, CLASSES.index(style.ground_class), np.uint8)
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
    return labels, slope


def _trees(roles, occupied, labels, slope, heights, style: StylePreset, grid: _Grid,
           rng: np.random.Generator) -> tuple[list[WorldObject], bool]:
    """Trees covering what is drawn; when none is drawn, groves on open land. Returns
    the trees and whether any were invented."""
    opts, cell, layout = grid.opts, grid.cell, grid.layout
    entries = roles.get(ROLE_TREE, [])
    batches: list[tuple[np.ndarray, str]] = []
    for cat, mask in entries:
        mask, _ = _drop_small(mask, grid.min_cells)
        inner = (ndimage.binary_erosion(mask, _disk(opts.tree_cover_inset_m / cell))
                 | (mask & (ndimage.distance_transform_edt(mask) * cell > opts.tree_cover_keep_m)))
        batches.append((_jittered_points(inner & ~occupied, opts.tree_spacing_m / cell, opts.tree_jitter, rng),
                        style.tree_category if cat == "tree" else cat))
    invented = False
    if not _union(entries, grid.shape).any() and style.open_land_trees_per_ha > 0:
        groves = fbm_smooth(grid.shape[0], rng) > opts.invented_grove_noise_min  # clustered, not sprinkled
        open_land = ~occupied & (slope < opts.invented_tree_max_slope) & (labels != CLASSES.index("rock"))
        spacing = opts.tree_spacing_m * opts.invented_tree_spacing_factor / cell
        pts = _jittered_points(groves & open_land, spacing, opts.tree_jitter, rng)
        hectares_per_candidate = (spacing * cell) ** 2 / 1e4
        # Groves cover a share of open land only: the factor keeps the style's density overall.
        keep = rng.uniform(size=len(pts)) < min(1.0, style.open_land_trees_per_ha * hectares_per_candidate
                                                 * opts.invented_grove_density_factor)
        batches.append((pts[keep], style.tree_category))
        invented = bool(keep.any())
    out = []
    ring = np.linspace(0, 2 * np.pi, 16, endpoint=False)
    red, blue = opts.tree_red_blue
    for pts, cat in batches:
        for r, c in pts:
            x, z = layout.x0_m + c * cell, layout.z0_m + r * cell
            crown = float(rng.uniform(*opts.tree_crown_m))
            h_m = float(rng.uniform(*opts.tree_height_m))
            out.append(WorldObject(0, cat, (x, float(_height_at(heights, layout, x, z)), z),
                                   [(x + crown * math.cos(t), z + crown * math.sin(t)) for t in ring], h_m, 0.0,
                                   (2 * crown, 2 * crown), (red, float(rng.uniform(*opts.tree_green)), blue), shape="tree",
                                   crown=_crown(cat)))
    return out, invented


@dataclass
class _Ground:
    """The shaped ground and what the objects' steps need of the layout."""

    grid: _Grid
    style: StylePreset
    roles: dict
    rng: np.random.Generator
    heights: np.ndarray
    d_out: np.ndarray
    water: np.ndarray
    road_drawn: np.ndarray
    road: np.ndarray
    bridge: np.ndarray
    lots: list
    warnings: list
    invented: list


def _shape_ground(layout: GroundLayout, opts: SketchOptions, noise_step: int = 1) -> _Ground:
    """Water, relief, lots and roads, levelled: the first steps of build_world."""
    rng = np.random.default_rng(opts.seed)
    style, _ = resolve_style(opts.style, opts.prompt)
    grid = _Grid(layout, opts)
    roles = _role_masks(layout)
    warnings: list[Problem] = []
    invented: list[str] = []

    water_drawn, road_drawn, water, road, bridge = _water_roads_bridges(roles, grid, warnings)
    heights, d_out = _relief(grid, water, style, rng, noise_step)
    lots = _lots(roles, water, grid)
    if not road.any() and not bridge.any() and len(lots) >= 2:
        road, bridge = _invent_roads(lots, water, heights, grid)
        invented.append("roads")
    road &= ~_rasterize_rects(lots, grid.xx, grid.zz)
    heights = _level_roads(heights, road, water, grid)
    heights = _level_lots(heights, lots, water, grid)
    return _Ground(grid, style, roles, rng, heights, d_out, water, road_drawn, road, bridge, lots, warnings, invented)


def relief_pass_step(resolution: int) -> int:
    """k: the iso warp's first passes work on every k-th vertex of a grid of this
    many vertices a side, the largest power of two that divides its cells and
    leaves at least RELIEF_PASS_CELLS of them: the warp needs the ground at the
    sketch's pixels, not at the world's cells."""
    cells, k = resolution - 1, 1
    while cells % (2 * k) == 0 and cells // (2 * k) >= RELIEF_PASS_CELLS:
        k *= 2
    return k


def build_relief(layout: GroundLayout, opts: SketchOptions, noise_step: int = 1) -> np.ndarray:
    """The heights build_world gives the layout, without its labels and objects: what the iso warp's
    next pass needs.

    Parameters
    ----------
    layout : GroundLayout
        The sketch on a (G, G) grid.
    opts : SketchOptions
        The build's options (relief, style, seed).
    noise_step : int
        The layout is every noise_step-th vertex of opts' grid, whose noise it takes
        (relief_pass_step); 1: the layout is opts' grid.

    Returns
    -------
    (G, G) float64
        Ground heights y in meters (Unity frame, y up), row 0 = south.
    """
    if noise_step == 1:
        return _shape_ground(layout, opts).heights
    return _shape_ground(layout, replace(opts, grid_resolution=layout.resolution), noise_step=noise_step).heights


def refine_heights(heights: np.ndarray, k: int) -> np.ndarray:
    """Heights on every k-th vertex of a finer grid, bilinear between.

    Parameters
    ----------
    heights : (G, G) float64
        Heights in meters on the coarse grid.
    k : int
        The fine grid's vertices per coarse cell; 1 returns `heights` itself.

    Returns
    -------
    ((G - 1) k + 1, (G - 1) k + 1) float64
        Heights in meters; the fine grid's vertex [i k, j k] is the coarse one [i, j].
    """
    if k == 1:
        return heights
    u = np.arange((heights.shape[0] - 1) * k + 1) / k
    return ndimage.map_coordinates(heights, np.meshgrid(u, u, indexing="ij"), order=1, mode="nearest")


def _crown(category: str) -> str:
    """The crown the concept image draws for a tree category: the one of the species
    the bundle places for it (CATEGORY_MAP)."""
    species = CATEGORY_MAP.get(category.lower(), {}).get("species", "broadleaf")
    return {"conifer": "cone", "palm": "palm"}.get(species, "round")


def build_world(layout: GroundLayout, opts: SketchOptions) -> SketchWorld:
    """The world for a ground layout, step by step: water, roads and bridges, relief,
    lots (and roads linking them when none is drawn), levelled roads and platforms,
    buildings, bridge decks, ground classes, trees.

    Parameters
    ----------
    layout : GroundLayout
        The sketch on a (G, G) grid (warp_to_ground).
    opts : SketchOptions
        Style, relief, object sizes and every shaping constant; opts.seed draws
        every random choice, in a fixed order: same layout, options and seed, same world.

    Returns
    -------
    SketchWorld
        The World (heights float64 (G, G) m, labels uint8 (G, G), water level,
        objects) with the roles it was asked to hold, what it invented, counts and
        warnings.
    """
    ground = _shape_ground(layout, opts)
    grid, style, roles, rng, warnings, invented = ground.grid, ground.style, ground.roles, ground.rng, ground.warnings, ground.invented
    heights, d_out, water, road_drawn, road, bridge, lots = (ground.heights, ground.d_out, ground.water, ground.road_drawn,
                                                             ground.road, ground.bridge, ground.lots)
    objects = _buildings(lots, heights, grid, rng) + _bridges(bridge, water, grid)
    labels, slope = _ground_labels(heights, water, road, d_out, roles, style, grid)
    clear_m = opts.tree_clearance_m
    occupied = _rasterize_rects(lots, grid.xx, grid.zz, clear_m) | ndimage.binary_dilation(road | water, _disk(clear_m / grid.cell))
    trees, trees_invented = _trees(roles, occupied, labels, slope, heights, style, grid, rng)
    if trees_invented:
        invented.append("trees")
    objects += trees
    for k, obj in enumerate(objects, start=1):
        obj.id = k

    view = WorldOptions(size_px=opts.render_px, elevation_deg=opts.elevation_deg, azimuth_deg=opts.azimuth_deg,
                        terrain_size_m=layout.size_m, relief_m=float(np.ptp(heights)), seed=opts.seed)
    world = World(view, layout.x0_m, layout.z0_m, heights, labels, opts.water_level_m if water.any() else None, objects)
    counts = {"buildings": len(lots), "bridges": sum(o.category == "bridge" for o in objects),
              "trees": len(trees)}
    # What the sketch asks for, as read: a road drawn across water is a bridge over it.
    intent = {"water": water, "road": road_drawn & ~water, "building": _union(roles.get(ROLE_PREFAB, []), grid.shape),
              "tree": _union(roles.get(ROLE_TREE, []), grid.shape)}
    return SketchWorld(world, style, intent, invented, counts, warnings, resolve_style(opts.style, opts.prompt)[1])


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
