"""Rugged synthetic worlds: mountain ground as real elevation models show it.

Ridged multifractal relief whose ridges run across the view (so the camera sees
their near faces and not the valleys behind them), carved by a few hundred steps of
stream-power erosion with talus creep, cut by fault scarps, steep right up to the
tile's edges, with a sea coast, a lake or no water. Labels, buildings and trees
follow the same conventions as `world.py` and come back as its `World`, so the same
renderer and evaluation apply.

Independent of the compiler's code (numpy, scipy and scikit-image only), as a test
oracle must be.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage, sparse
from scipy.sparse import linalg as splinalg
from skimage import morphology

from .monocular import MonocularOptions
from .world import CLASSES, SynthObject, World

WATER_KINDS = ("sea", "lake", "none")


@dataclass
class RuggedOptions:
    """A rugged world and its camera. Heights in metres; the world depends on
    azimuth_deg (its ridges run across the view), not on elevation_deg."""

    size_px: int = 512  # width of the rendered image
    elevation_deg: float = 30.0  # 25-45 is the range the generator is built for
    azimuth_deg: float = 45.0  # camera heading about +Y, from +z toward +x
    terrain_size_m: float = 400.0  # side of the square terrain
    relief_m: float = 90.0  # highest minus lowest ground, sea floor included
    grid_resolution: int = 513  # height samples a side
    water: str = "sea"  # "sea", "lake" or "none"
    n_buildings: int = 10  # placed where level enough ground allows
    n_trees: int = 60  # placed likewise
    rotated_buildings: bool = True  # False: axis-aligned
    erosion_steps: int = 300  # iterations of the stream-power erosion on the coarse grid
    n_faults: int = 2  # 0, 1 or 2 scarps
    seed: int = 0  # every random draw of the world
    depth_kind: str = "metric"  # one of synth.monocular.KINDS
    depth_format: str = "exr"  # "exr", "npy" or "png16"
    depth: MonocularOptions = field(default_factory=MonocularOptions)  # the noisy kinds' errors

    def __post_init__(self) -> None:
        if self.water not in WATER_KINDS:
            raise ValueError(f"RuggedOptions.water must be one of {WATER_KINDS}, got {self.water!r}")
        if not 0 <= self.n_faults <= 2:
            raise ValueError(f"RuggedOptions.n_faults must be 0, 1 or 2, got {self.n_faults}")


# How far the highest ground leans down the view, as a share of the tile.
LEAN_SHARE = 0.06
RIDGED_SHARE = 0.55
RIDGE_STRETCH = 1.4
# At most this share of the tile, low ground outside the lake, is lifted above its level.
LAKE_MAX_LIFTED = 0.01
# A fault's throw along its strike falls to this share of its largest.
FAULT_FADE_MIN = 0.35
# Slope thresholds of the labels (rise over run).
ROCK_SLOPE = math.tan(math.radians(38.0))
SAND_ABOVE_WATER_M = 1.5
SNOW_QUANTILE = 0.93  # of land heights
# Buildings stand where their footprint's ground varies by less than this.
BUILDING_MAX_SPREAD_M = 1.2


def _smooth_noise(freq: float, rng: np.random.Generator, axes: tuple[np.ndarray, np.ndarray],
                  stretch: float) -> np.ndarray:
    """Cubic-spline value noise at the points of `axes` (two (G, G) coordinate
    arrays in tile units), unit standard deviation; `freq`
    lattice cells per tile width along the view (axes[0]), `freq / stretch` across
    it (features `stretch` times longer across the view)."""
    along, across = axes  # (G, G) coordinates in tile units
    jitter = rng.uniform(-0.35, 0.35)  # a little rotation per octave, so ridges are not all parallel
    c, s = math.cos(jitter), math.sin(jitter)
    a = (c * along - s * across) * freq
    b = (s * along + c * across) * freq / stretch
    a0, b0 = math.floor(a.min()) - 2, math.floor(b.min()) - 2
    shape = (int(math.ceil(a.max())) - a0 + 3, int(math.ceil(b.max())) - b0 + 3)
    lattice = rng.standard_normal(shape)
    out = ndimage.map_coordinates(lattice, [a - a0, b - b0], order=3, mode="nearest")
    return (out - out.mean()) / max(float(out.std()), 1e-12)


def _ridged_multifractal(rng: np.random.Generator, axes, octaves: int = 7, base_freq: float = 3.0,
                         stretch: float = 1.8, lacunarity: float = 2.0, gain: float = 1.8, h_exp: float = 0.9,
                         warp: float = 0.08) -> np.ndarray:
    """Ridged multifractal relief (after Musgrave), (G, G) in [0, 1]: ridges along
    the zero lines of each octave's noise n, (1 - |n|)^2, rounded at the crest on
    the broad octaves, each octave weighted by the one before so the fine detail
    sits on the ridges and the valleys stay smoother. The domain is warped by a
    smooth noise so ridges wander instead of following the lattice's arcs."""
    along, across = axes
    axes = (along + warp * _smooth_noise(3.0, rng, axes, 1.0), across + warp * _smooth_noise(3.0, rng, axes, 1.0))
    result = np.zeros(along.shape)
    weight = np.ones(along.shape)
    freq = base_freq
    for i in range(octaves):
        n = 0.5 * _smooth_noise(freq, rng, axes, stretch ** (1.0 / (1 + 0.5 * i)))
        signal = np.clip(1.0 - np.sqrt(n * n + (0.08 / (1 + 2 * i)) ** 2), 0.0, 1.0) ** 2 * weight
        result += signal * lacunarity ** (-i * h_exp)
        weight = np.clip(signal * gain, 0.0, 1.0)
        freq *= lacunarity
    result -= result.min()
    return result / max(float(result.max()), 1e-12)


def _fbm(rng: np.random.Generator, axes, octaves: int = 6, base_freq: float = 1.5, h_exp: float = 0.9) -> np.ndarray:
    """Fractional Brownian relief, (G, G) in [0, 1]: octaves of noise with
    amplitude falling as freq^-h_exp (rolling massifs and spurs under the ridges)."""
    out = np.zeros(axes[0].shape)
    freq = base_freq
    for i in range(octaves):
        out += _smooth_noise(freq, rng, axes, 1.2) * 2.0 ** (-i * h_exp)
        freq *= 2.0
    out -= out.min()
    return out / max(float(out.max()), 1e-12)


def _lean_away(h: np.ndarray, along_px: tuple[float, float], shift_px: float) -> np.ndarray:
    """Heights (G, G) resampled so that high ground moves `shift_px` cells per unit
    height down the view (along_px: the view's direction in (row, column) cells):
    ridges lean away from the camera, steeper on their far faces (hidden valleys
    behind them, as behind tilted fault blocks) and gentler on the near ones."""
    g0, g1 = h.shape
    rows, cols = np.meshgrid(np.arange(g0, dtype=np.float64), np.arange(g1, dtype=np.float64), indexing="ij")
    lift = (h - h.min()) / max(float(np.ptp(h)), 1e-12) * shift_px
    return ndimage.map_coordinates(h, [rows - lift * along_px[0], cols - lift * along_px[1]], order=3, mode="mirror")


# The 8 neighbours as (row, column) offsets and their distances in cells.
_NEIGHBOURS = [(0, 1), (0, -1), (1, 0), (-1, 0), (1, 1), (1, -1), (-1, 1), (-1, -1)]
_NEIGHBOUR_DIST = np.array([1.0, 1.0, 1.0, 1.0, math.sqrt(2), math.sqrt(2), math.sqrt(2), math.sqrt(2)])


def _drainage_area(h: np.ndarray, spread: float = 2.0) -> np.ndarray:
    """Cells draining through each cell of a (G, G) grid, itself included, (G, G).

    Multiple flow directions (Freeman): a cell passes its water to all lower
    neighbours in proportion to slope^spread, so flow on a plane spreads instead of
    running down parallel grid lines, and gathers in hollows. A = 1 + the donors'
    shares of their A: in order of descending height every donor comes before its
    receivers, so the system is lower triangular. Water crossing the border leaves
    the tile."""
    g0, g1 = h.shape
    n = g0 * g1
    idx = np.arange(n).reshape(g0, g1)
    src, dst, wts = [], [], []
    total = np.zeros((g0, g1))
    for (dr, dc), dist in zip(_NEIGHBOURS, _NEIGHBOUR_DIST):
        r0, r1 = max(0, -dr), g0 - max(0, dr)
        c0, c1 = max(0, -dc), g1 - max(0, dc)
        here = h[r0:r1, c0:c1]
        there = h[r0 + dr : r1 + dr, c0 + dc : c1 + dc]
        w = np.maximum(here - there, 0.0) / dist
        w = w ** spread
        total[r0:r1, c0:c1] += w
        down = w > 0
        src.append(idx[r0:r1, c0:c1][down])
        dst.append(idx[r0 + dr : r1 + dr, c0 + dc : c1 + dc][down])
        wts.append(w[down])
    # Border cells also shed water out of the tile, down the slope they had (an
    # open boundary: no rim, no flat border): add that outflow to their totals.
    hp = np.pad(h, 1, mode="reflect", reflect_type="odd")
    border = np.zeros((g0, g1), bool)
    border[0], border[-1], border[:, 0], border[:, -1] = True, True, True, True
    for (dr, dc), dist in zip(_NEIGHBOURS, _NEIGHBOUR_DIST):
        out = np.maximum(h - hp[1 + dr : 1 + dr + g0, 1 + dc : 1 + dc + g1], 0.0) / dist
        rows, cols = np.meshgrid(np.arange(g0) + dr, np.arange(g1) + dc, indexing="ij")
        leaves = border & ((rows < 0) | (rows >= g0) | (cols < 0) | (cols >= g1))
        total += np.where(leaves, out ** spread, 0.0)
    src, dst, wts = np.concatenate(src), np.concatenate(dst), np.concatenate(wts)
    share = wts / total.reshape(-1)[src]
    order = np.argsort(-h.reshape(-1), kind="stable")
    rank = np.empty(n, np.int64)
    rank[order] = np.arange(n)
    system = sparse.identity(n, format="csr") - sparse.csr_matrix((share, (rank[dst], rank[src])), shape=(n, n))
    area = np.empty(n)
    area[order] = splinalg.spsolve_triangular(system, np.ones(n), lower=True)
    return area.reshape(g0, g1)


def _steepest_pairs(h: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each cell's steepest descent as flat index pairs (high, low) and the run in
    cells, so that the drop is h[high] - h[low] (N,). A border cell draining out of
    the tile uses the odd-reflection pad's virtual neighbour, whose drop equals the
    rise from the inner neighbour opposite: (high, low) = (that inner cell, the
    cell). A pit pairs with itself (drop 0)."""
    g0, g1 = h.shape
    hp = np.pad(h, 1, mode="reflect", reflect_type="odd")
    best = np.zeros((g0, g1))
    k = np.full((g0, g1), len(_NEIGHBOURS))  # the last slot: no descent
    for i, ((dr, dc), d) in enumerate(zip(_NEIGHBOURS, _NEIGHBOUR_DIST)):
        slope = (h - hp[1 + dr : 1 + dr + g0, 1 + dc : 1 + dc + g1]) / d
        better = slope > best
        best = np.where(better, slope, best)
        k = np.where(better, i, k)
    offsets = np.array(_NEIGHBOURS + [(0, 0)])
    rows, cols = np.meshgrid(np.arange(g0), np.arange(g1), indexing="ij")
    r2, c2 = rows + offsets[k, 0], cols + offsets[k, 1]
    inside = (r2 >= 0) & (r2 < g0) & (c2 >= 0) & (c2 < g1)
    here = rows * g1 + cols
    mirror = np.clip(rows - offsets[k, 0], 0, g0 - 1) * g1 + np.clip(cols - offsets[k, 1], 0, g1 - 1)
    high = np.where(inside, here, mirror).reshape(-1)
    low = np.where(inside, r2 * g1 + c2, here).reshape(-1)
    return high, low, np.append(_NEIGHBOUR_DIST, 1.0)[k].reshape(-1)


def _erode(h: np.ndarray, cell_m: float, steps: int, incision_m_per_step: float, talus: float,
           routing_every: int = 25, channel_cells: float = 25.0, creep: float = 0.01) -> np.ndarray:
    """Stream-power erosion with hillslope creep and talus, `steps` explicit steps
    on a (G, G) grid in metres. Channels (cells draining more than
    `channel_cells` cells) are lowered by E ~ (A - A_c)^0.5 S (A the drainage area,
    S the steepest slope; no deposition: V-shaped valleys, no flood plains), never
    below their steepest-descent neighbour; the ground creeps (linear diffusion,
    `creep` of the Laplacian per step) and slides where steeper than the talus
    slope. Drainage and descent directions are recomputed every `routing_every`
    steps."""
    h = h.copy()
    for step in range(steps):
        if step % routing_every == 0:
            stream = np.sqrt(np.maximum(_drainage_area(h) - channel_cells, 0.0)).reshape(-1)
            high, low, run = _steepest_pairs(h)
            run_m = run * cell_m
        flat = h.reshape(-1)
        drop = np.maximum(flat[high] - flat[low], 0.0)
        power = stream * drop / run_m
        # The strongest channel incises incision_m_per_step; never below its receiver.
        erosion = incision_m_per_step * power / max(float(power.max()), 1e-12)
        h = (flat - np.minimum(erosion, 0.5 * drop)).reshape(h.shape)
        hp = np.pad(h, 1, mode="reflect", reflect_type="odd")
        h = h + creep * (hp[:-2, 1:-1] + hp[2:, 1:-1] + hp[1:-1, :-2] + hp[1:-1, 2:] - 4.0 * h)
        if step % 2 == 0:
            h = _talus(h, cell_m, talus, rate=0.4)
    return h


def _talus(h: np.ndarray, cell_m: float, talus: float, rate: float) -> np.ndarray:
    """One step of thermal erosion: where a neighbour lies lower than the talus
    slope allows, `rate` of the excess slides down to it (4 neighbours)."""
    out = h.copy()
    limit = talus * cell_m
    for axis in (0, 1):
        d = np.diff(h, axis=axis)  # h[i+1] - h[i]
        move = rate * 0.5 * np.sign(d) * np.maximum(np.abs(d) - limit, 0.0)
        if axis == 0:
            out[1:, :] -= move
            out[:-1, :] += move
        else:
            out[:, 1:] -= move
            out[:, :-1] += move
    return out


def _faults(h: np.ndarray, xx: np.ndarray, zz: np.ndarray, n: int, size_m: float, cell_m: float,
            relief_m: float, rng: np.random.Generator) -> tuple[np.ndarray, list[dict]]:
    """Fault scarps on heights (G, G) in metres, xx and zz (G, G) metres from the
    tile's south-west corner: along a random line the ground on the side the
    normal points to drops by a throw of 6-30% of the relief, largest at the
    line's point and fading to 35% of it along the strike; the step is as steep
    as a fresh scarp (55-70 degrees at its middle). Returns the heights and each scarp's parameters (tile-local metres)."""
    scarps = []
    for _ in range(n):
        px, pz = rng.uniform(0.25, 0.75, 2) * size_m
        angle = rng.uniform(0, math.pi)
        nx, nz = math.cos(angle), math.sin(angle)  # the fault's normal
        throw = rng.uniform(0.06, 0.30) * relief_m
        fade_m = rng.uniform(0.5, 1.2) * size_m
        # The tanh step's steepest slope, throw / (2 width), is that of a fresh scarp (55-70 deg).
        width = max(throw / (2.0 * math.tan(math.radians(rng.uniform(55.0, 70.0)))), cell_m)
        dist = (xx - px) * nx + (zz - pz) * nz  # metres across the fault
        along = -(xx - px) * nz + (zz - pz) * nx
        fade = FAULT_FADE_MIN + (1.0 - FAULT_FADE_MIN) * np.exp(-(along / fade_m) ** 2)
        h = h - throw * fade * 0.5 * (1.0 + np.tanh(dist / width))
        scarps.append({"point_m": [float(px), float(pz)], "normal": [nx, nz], "throw_m": float(throw),
                       "fade_length_m": float(fade_m), "width_m": float(width)})
    return h, scarps


def _relief(opts: RuggedOptions, rng: np.random.Generator) -> tuple[np.ndarray, float | None, np.ndarray, list[dict]]:
    """Heights (G, G) in metres above the lowest ground, the water level (None
    without water), the water mask (G, G) and the fault scarps (world metres)."""
    g = opts.grid_resolution
    size = opts.terrain_size_m
    az = math.radians(opts.azimuth_deg)
    fwd = (math.sin(az), math.cos(az))  # the view's horizontal direction in (x, z)
    # The noise is made on a grid `pad` cells wider on every side, so that leaning
    # resamples real relief at the tile's edges (no mirrored fold there).
    pad = int(math.ceil(LEAN_SHARE * (g - 1))) + 2
    u = (np.arange(-pad, g + pad)) / (g - 1)
    zz, xx = np.meshgrid(u, u, indexing="ij")  # row = z (south first), column = x
    along = xx * fwd[0] + zz * fwd[1]
    across = xx * fwd[1] - zz * fwd[0]
    h = RIDGED_SHARE * _ridged_multifractal(rng, (along, across), stretch=RIDGE_STRETCH)
    h += (1.0 - RIDGED_SHARE) * _fbm(rng, (along, across))
    h = _lean_away(h, (fwd[1], fwd[0]), LEAN_SHARE * (g - 1))[pad:-pad, pad:-pad]
    xx, zz = xx[pad:-pad, pad:-pad], zz[pad:-pad, pad:-pad]
    if opts.water == "sea":
        # A coast: the tile tilts down into the sea, which lies beyond the land
        # or to a side of it as seen from the camera (a coast seen from the sea
        # would show only slopes facing the camera).
        sea = math.atan2(fwd[1], fwd[0]) + rng.uniform(-1.0, 1.0) * math.radians(100.0)
        ramp = -((xx - 0.5) * math.cos(sea) + (zz - 0.5) * math.sin(sea))
        h += 0.6 * ramp  # a plane: no shelf, the coast as steep as the ground it cuts
    elif opts.water == "lake":
        # The basin is pressed into the lowest broad ground of the tile's middle, so
        # its lake does not stand above the valleys around it.
        r = rng.uniform(0.10, 0.15)
        broad = ndimage.gaussian_filter(h, 0.1 * g)
        middle = (xx > 0.3) & (xx < 0.7) & (zz > 0.3) & (zz < 0.7)
        low = np.unravel_index(int(np.argmin(np.where(middle, broad, np.inf))), h.shape)
        cx, cz = float(xx[low]) + rng.uniform(-0.05, 0.05), float(zz[low]) + rng.uniform(-0.05, 0.05)
        h -= 0.4 * np.exp(-((xx - cx) ** 2 + (zz - cz) ** 2) / (2 * r * r))
    h = (h - h.min()) / max(float(np.ptp(h)), 1e-12) * opts.relief_m

    # Erosion on a grid of half the resolution (the valleys it cuts are several
    # cells wide), its change added back to the full grid.
    coarse = h[::2, ::2]
    cell_coarse = size / (coarse.shape[0] - 1)
    eroded = _erode(coarse, cell_coarse, opts.erosion_steps, incision_m_per_step=0.002 * opts.relief_m,
                    talus=math.tan(math.radians(50.0)))
    delta = eroded - coarse
    idx = np.arange(g) * (coarse.shape[0] - 1) / (g - 1)
    rows, cols = np.meshgrid(idx, idx, indexing="ij")
    h = h + ndimage.map_coordinates(delta, [rows, cols], order=1, mode="nearest")

    cell = size / (g - 1)
    h, scarps = _faults(h, xx * size, zz * size, opts.n_faults, size, cell, opts.relief_m, rng)
    for _ in range(6):  # fresh scarps and ridge crests settle to a steep talus
        h = _talus(h, cell, math.tan(math.radians(62.0)), rate=0.5)
    scale = opts.relief_m / max(float(np.ptp(h)), 1e-12)
    h = (h - h.min()) * scale
    for scarp in scarps:  # in world metres, as the heights now are
        scarp["point_m"] = [scarp["point_m"][0] - size / 2, scarp["point_m"][1] - size / 2]
        scarp["throw_m"] *= scale

    level: float | None = None
    water = np.zeros((g, g), bool)
    if opts.water == "sea":
        level = float(np.quantile(h, rng.uniform(0.18, 0.30)))
        water = h < level  # the sea, and lagoons behind the coast at its level
    elif opts.water == "lake":
        h, level, water = _lake(h, (xx - cx) ** 2 + (zz - cz) ** 2, r, rng.uniform(0.03, 0.07), opts.relief_m)
    if level is not None:
        # Other ground below the level is lifted just above it: the renderer's water
        # plane covers the whole tile, and it is dry land in the labels.
        lifted = (h < level) & ~water
        h = np.where(lifted, level + 0.3 + 0.2 * (level - h) / max(level - float(h.min()), 1e-9), h)
    return h, level, water, scarps


def _lake(h: np.ndarray, dist2: np.ndarray, radius: float, share: float, relief_m: float
          ) -> tuple[np.ndarray, float, np.ndarray]:
    """A lake in the basin within `radius` (tile units; dist2: squared distance
    to the basin's centre, (G, G)) covering about `share` of the tile, never
    above the height where the basin spills to the border (so it stays inside
    it) nor so high that it would flood more than LAKE_MAX_LIFTED of the tile
    elsewhere. Where that leaves less than a third of `share` (erosion has cut
    the basin open), a hollow is pressed in and the heights rescaled to keep the
    relief. Returns heights, level and water mask (G, G)."""
    for attempt in range(3):
        floor = np.unravel_index(int(np.argmin(np.where(dist2 < radius * radius, h, np.inf))), h.shape)
        seed = h.copy()
        seed[1:-1, 1:-1] = h.max()
        # The floor's spill height: its depression filled up to the lowest pass out.
        spill = float(morphology.reconstruction(seed, h, method="erosion")[floor])
        lo, hi = float(h[floor]), max(spill - 0.2, float(h[floor]))
        for _ in range(16):  # the level whose lake covers `share` of the tile, flooding little else
            mid = 0.5 * (lo + hi)
            below = h < mid
            lab, _ = ndimage.label(below)
            lake = float((lab == lab[floor]).mean())
            if lake < share and below.mean() - lake < LAKE_MAX_LIFTED:
                lo = mid
            else:
                hi = mid
        lab, _ = ndimage.label(h < lo)
        water = (lab == lab[floor]) & (lab > 0)
        if water.mean() >= share / 3 or attempt == 2:
            return h, lo, water
        h = h - 0.15 * relief_m * np.exp(-dist2 / (2 * (0.6 * radius) ** 2))
        h = (h - h.min()) * relief_m / max(float(np.ptp(h)), 1e-12)
    raise AssertionError("unreachable")


def _labels(h: np.ndarray, water: np.ndarray, level: float | None, cell_m: float) -> np.ndarray:
    gz, gx = np.gradient(h, cell_m)
    slope = np.hypot(gx, gz)
    labels = np.zeros(h.shape, np.uint8)  # grass
    land = ~water
    snow_line = float(np.quantile(h[land], SNOW_QUANTILE)) if land.any() else float(h.max())
    labels[(h > snow_line) & (slope < 1.2)] = CLASSES.index("snow")  # snow does not hold on cliffs
    labels[slope > ROCK_SLOPE] = CLASSES.index("rock")
    if level is not None:
        shore = ndimage.binary_dilation(water, iterations=max(1, int(round(6.0 / cell_m))))
        labels[land & shore & (h < level + SAND_ABOVE_WATER_M) & (slope < ROCK_SLOPE)] = CLASSES.index("sand")
        labels[water] = CLASSES.index("water")
    return labels


def make_rugged_world(opts: RuggedOptions) -> World:
    """A rugged world, deterministic per (seed, options)."""
    rng = np.random.default_rng([opts.seed, 1919])
    h, level, water, scarps = _relief(opts, rng)
    size = opts.terrain_size_m
    world = World(opts, -size / 2, -size / 2, h, _labels(h, water, level, size / (h.shape[0] - 1)), level,
                  features={"generator": "rugged", "faults": scarps, "water": opts.water})
    _place_objects(world, rng)
    return world


def footprint_corners(x: float, z: float, w: float, d: float, yaw: float) -> list[tuple[float, float]]:
    """A box's [x, z] corners with world.py's convention (Unity yaw about +Y:
    local x -> (cos, -sin) in (x, z))."""
    c, s = math.cos(yaw), math.sin(yaw)
    return [(x + c * dx + s * dz, z - s * dx + c * dz)
            for dx, dz in ((-w / 2, -d / 2), (w / 2, -d / 2), (w / 2, d / 2), (-w / 2, d / 2))]


def footprint_samples(x: float, z: float, w: float, d: float, yaw: float, n: int = 6) -> np.ndarray:
    """Points spread over a box's footprint, edges included, with world.py's yaw convention.

    Parameters
    ----------
    x, z : float
        The box's center, meters, Unity frame.
    w, d : float
        Its width along local x and depth along local z, meters.
    yaw : float
        Unity yaw about +Y, radians: local x -> (cos yaw, -sin yaw) in (x, z).
    n : int
        Samples along each side.

    Returns
    -------
    (n * n, 2) float64
        [x, z] points, meters.
    """
    c, s = math.cos(yaw), math.sin(yaw)
    dx, dz = np.meshgrid(np.linspace(-w / 2, w / 2, n), np.linspace(-d / 2, d / 2, n))
    dx, dz = dx.ravel(), dz.ravel()
    return np.stack([x + c * dx + s * dz, z - s * dx + c * dz], axis=1)


def _place_objects(world: World, rng: np.random.Generator) -> None:
    """Buildings where a builder would put them (ground within
    BUILDING_MAX_SPREAD_M under the whole footprint, grass or sand), trees on grass."""
    opts = world.options
    size = opts.terrain_size_m
    cell = world.cell_m
    grass, sand = CLASSES.index("grass"), CLASSES.index("sand")
    taken: list[tuple[float, float, float]] = []

    def clear(x: float, z: float, radius: float) -> bool:
        return not any(math.hypot(x - a, z - b) < radius + r + 1.0 for a, b, r in taken)

    # Candidate sites: cells whose ground, smoothed over ~10 m, is gentle.
    gz, gx = np.gradient(ndimage.uniform_filter(world.heights_m, max(3, int(round(10.0 / cell)))), cell)
    gentle = (np.hypot(gx, gz) < 0.15) & np.isin(world.labels, [grass, sand])
    margin = int(round(0.10 * (world.heights_m.shape[0] - 1)))
    gentle[:margin], gentle[-margin:], gentle[:, :margin], gentle[:, -margin:] = False, False, False, False
    sites = np.argwhere(gentle)
    for _ in range(opts.n_buildings * 60 if len(sites) else 0):
        if sum(o.category == "building" for o in world.objects) >= opts.n_buildings:
            break
        row, col = sites[rng.integers(len(sites))]
        x = world.x0_m + (col + rng.uniform(-0.5, 0.5)) * cell
        z = world.z0_m + (row + rng.uniform(-0.5, 0.5)) * cell
        w, d = rng.uniform(7, 16), rng.uniform(6, 12)
        yaw = float(rng.uniform(-np.pi / 4, np.pi / 4)) if opts.rotated_buildings else 0.0
        radius = 0.5 * math.hypot(w, d)
        if not clear(x, z, radius):
            continue
        pts = footprint_samples(x, z, w, d, yaw, n=int(math.ceil(max(w, d) / (0.5 * cell))) + 1)  # every cell under it
        ground = world.height_at(pts[:, 0], pts[:, 1])
        if np.ptp(ground) > BUILDING_MAX_SPREAD_M or not np.isin(world.label_at(pts[:, 0], pts[:, 1]), [grass, sand]).all():
            continue
        corners = footprint_corners(x, z, w, d, yaw)
        base = float(ground.min())
        height = float(rng.uniform(5, 14))
        color = tuple(float(v) for v in rng.uniform(0.45, 0.9, 3))
        world.objects.append(SynthObject(len(world.objects) + 1, "building", (float(x), base, float(z)), corners,
                                         height, yaw, (float(w), float(d)), color))
        taken.append((x, z, radius))
    ring = np.linspace(0, 2 * np.pi, 16, endpoint=False)
    for _ in range(opts.n_trees * 30):
        if sum(o.category == "tree" for o in world.objects) >= opts.n_trees:
            break
        x, z = rng.uniform(world.x0_m + 8, world.x0_m + size - 8, 2)
        crown = float(rng.uniform(1.8, 3.2))
        if not clear(x, z, crown):
            continue
        xs = np.concatenate([[x], x + crown * np.cos(ring[::2])])
        zs = np.concatenate([[z], z + crown * np.sin(ring[::2])])
        if not (world.label_at(xs, zs) == grass).all():
            continue
        base = float(world.height_at(x, z))
        height = float(rng.uniform(6, 11))
        world.objects.append(SynthObject(len(world.objects) + 1, "tree", (float(x), base, float(z)),
                                         [(x + crown * math.cos(t), z + crown * math.sin(t)) for t in ring], height, 0.0,
                                         (2 * crown, 2 * crown), (0.15, float(rng.uniform(0.35, 0.5)), 0.12)))
        taken.append((x, z, crown))


SWEEP_DEPTH_KINDS = ("metric", "affine", "disparity", "noisy_affine", "noisy_disparity")


def rugged_sweep_cases(kinds: tuple[str, ...] = SWEEP_DEPTH_KINDS) -> list[dict]:
    """The accuracy sweep: 12 rugged worlds (seed, water, relief) x elevations
    {25, 30, 35, 45} x depth kinds (synth.monocular.KINDS, all five by default: 240
    cases), each a dict of RuggedOptions keyword arguments."""
    worlds = [dict(seed=s, water=w, relief_m=r, azimuth_deg=az)
              for s, (w, r, az) in enumerate([("sea", 90.0, 45.0), ("lake", 90.0, 45.0), ("none", 110.0, 45.0),
                                              ("sea", 120.0, 30.0), ("lake", 100.0, 60.0), ("none", 80.0, 45.0),
                                              ("sea", 80.0, 225.0), ("lake", 120.0, 135.0), ("none", 90.0, 315.0),
                                              ("sea", 100.0, 45.0), ("lake", 110.0, 20.0), ("none", 120.0, 70.0)], start=101)]
    return [dict(world, elevation_deg=el, depth_kind=kind)
            for world in worlds for el in (25.0, 30.0, 35.0, 45.0) for kind in kinds]


def scene_prompt(opts: RuggedOptions) -> str:
    """The scene.json prompt of a rugged world: its kind of water named."""
    water = {"sea": "a sea coast", "lake": "a mountain lake", "none": "no water"}[opts.water]
    return f"synthetic rugged mountain country with fault scarps, {water}, houses and trees"
