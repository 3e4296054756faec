"""Water bodies: connected water regions -> level, outline polygon, carved lake bed."""
from __future__ import annotations

import cv2
import numpy as np
from scipy import ndimage
from skimage import measure

from ..bundle.model import WaterBody
from ..defaults import (WATER_BED_BELOW_LEVEL_M, WATER_LEVEL_ERODE_CELLS, WATER_LEVEL_MIN_VERTICES,
                        WATER_OUTLINE_TOLERANCE_CELLS, WATER_WARP_COARSE_SIGMA, WATER_WARP_SHORE_M, WATER_WARP_SMOOTH_M,
                        WATER_WARP_SUPPORT, TerrainOptions)
from .filters import distance_cells
from .grid import TerrainGrid

_MARGIN = WATER_LEVEL_ERODE_CELLS + 1  # cells around a water body's bounding box: wider than the erosion


def extract_water(heights_m: np.ndarray, water: np.ndarray, grid: TerrainGrid, opts: TerrainOptions,
                  visible: np.ndarray | None = None) -> tuple[np.ndarray, list[WaterBody]]:
    """Water bodies of a vertex mask, and the heights with each lake bed lowered below its level
    (smoothly from the shore to water_depth_m).

    The level is the median height of the body's visible, interior vertices (the depth
    map sees the water surface itself, which is level). Bodies under
    min_water_area_m2 are left out, as land.

    Parameters
    ----------
    heights_m : (R, R) float64
        Heights in meters, row 0 = south.
    water : (R, R) bool
        Water vertices; each 4-connected region is a body.
    grid : TerrainGrid
    opts : TerrainOptions
        min_water_area_m2, shore_width_m, water_depth_m.
    visible : (R, R) bool, optional
        Vertices the image sees; the level is taken from them where a body has
        WATER_LEVEL_MIN_VERTICES.

    Returns
    -------
    heights : (R, R) float64
        A copy with the beds carved, meters.
    bodies : list of WaterBody
        Largest first: level_m, outline_m ([x, z] meters, counter-clockwise seen from
        above), area_m2.
    """
    heights = heights_m.copy()
    bodies: list[WaterBody] = []
    for box, mask, _, level, area in _leveled_bodies(heights_m, water, grid, opts, visible):
        dist_m = distance_cells(mask) * grid.cell_m  # to the shore
        ramp = np.clip(dist_m / max(opts.shore_width_m, 1e-6), 0.0, 1.0)
        ramp = ramp * ramp * (3 - 2 * ramp)  # smoothstep: no kink at the shore
        bed = level - WATER_BED_BELOW_LEVEL_M - opts.water_depth_m * ramp
        region = heights[box]
        region[mask] = np.minimum(region[mask], bed[mask])
        outline = _outline(mask, grid, box[0].start, box[1].start)
        if len(outline) < 3:
            continue
        bodies.append(WaterBody(id=f"water_{len(bodies)}", level_m=level, outline_m=outline, area_m2=area))
    return heights, bodies


def level_shores(heights_m: np.ndarray, water: np.ndarray, grid: TerrainGrid, opts: TerrainOptions,
                 visible: np.ndarray | None = None) -> np.ndarray:
    """Heights with the land near water moved by the water surface's departure from
    its level, fading to nothing shore_blend_m from the shore.

    A water surface is level, so where its measured heights depart from the body's
    level (extract_water's: the median of its seen interior) the depth is warped
    there, as a monocular model's is, and the bank beside it by as much: carving
    the bed level then leaves the bank standing as a step over the shore. The
    departure is read on every body's seen cells at least WATER_WARP_SHORE_M inside
    its shore and fitted as a local plane under a Gaussian (WATER_WARP_SMOOTH_M:
    pixel noise averages out, a warp does not, and a plane carries a sloping warp
    out to the shore), counted fully where WATER_WARP_SUPPORT of the Gaussian's
    weight lies on such cells and less further out, and taken off the land by a
    smoothstep of the distance to the water. Exact depth gives a level surface, and
    nothing moves.

    Parameters
    ----------
    heights_m : (R, R) float64
        Heights in meters, row 0 = south.
    water : (R, R) bool
        Water vertices; each 4-connected region is a body.
    grid : TerrainGrid
    opts : TerrainOptions
        min_water_area_m2, shore_blend_m.
    visible : (R, R) bool, optional
        Vertices the image sees (as extract_water's).

    Returns
    -------
    (R, R) float64
        A copy, meters; the same values where no body departs from its level.
    """
    if opts.shore_blend_m <= 0:
        return heights_m.copy()
    departure = np.zeros_like(heights_m)
    seen = np.zeros(heights_m.shape, bool)
    for box, mask, use, level, _ in _leveled_bodies(heights_m, water, grid, opts, visible):
        # Only well inside the shore: the cells near it mix in the bank where the
        # mask reaches onto it, and a plane fitted to them would carry that out onto
        # the land.
        inner = use & (distance_cells(mask) * grid.cell_m > WATER_WARP_SHORE_M)
        if inner.sum() < WATER_LEVEL_MIN_VERTICES:
            continue
        departure[box][inner] = heights_m[box][inner] - level
        seen[box] |= inner
    if not seen.any():
        return heights_m.copy()
    weight, mean = _smooth_departure(departure, seen, WATER_WARP_SMOOTH_M / grid.cell_m)
    support = np.clip(weight / WATER_WARP_SUPPORT, 0.0, 1.0)
    fade = np.clip(distance_cells(~water) * grid.cell_m / opts.shore_blend_m, 0.0, 1.0)
    fade = 1.0 - fade * fade * (3 - 2 * fade)
    return heights_m - fade * support * mean


def _leveled_bodies(heights_m: np.ndarray, water: np.ndarray, grid: TerrainGrid, opts: TerrainOptions,
                    visible: np.ndarray | None):
    """The water bodies (4-connected regions of `water`) of at least
    min_water_area_m2, largest first, each as (box, mask, level_cells, level_m,
    area_m2): its bounding box plus a margin wider than the erosion (every step on
    it sees the same cells it would on the whole grid), its cells in the box, the
    cells that give its level (_level_cells) and the level (their median height)."""
    labels, n = ndimage.label(water)
    if n == 0:
        return
    cell_area = (grid.size_x_m / (grid.resolution - 1)) * (grid.size_z_m / (grid.resolution - 1))
    sizes = np.bincount(labels.reshape(-1), minlength=n + 1)[1:]  # cells per body
    boxes = ndimage.find_objects(labels)
    for k in np.argsort(-sizes, kind="stable"):
        area = float(sizes[k]) * cell_area
        if area < opts.min_water_area_m2:
            continue
        rows_sl, cols_sl = boxes[k]
        box = (slice(max(rows_sl.start - _MARGIN, 0), rows_sl.stop + _MARGIN),
               slice(max(cols_sl.start - _MARGIN, 0), cols_sl.stop + _MARGIN))
        mask = labels[box] == k + 1
        use = _level_cells(mask, None if visible is None else visible[box])
        yield box, mask, use, float(np.median(heights_m[box][use])), area


def _smooth_departure(values: np.ndarray, known: np.ndarray, sigma: float) -> tuple[np.ndarray, np.ndarray]:
    """_local_plane of a field on a grid coarse enough that sigma spans
    WATER_WARP_COARSE_SIGMA cells (block means of the known cells), interpolated
    back (bilinear): the field is smooth on that scale, and the fit's cost stays a
    small share of the grid's. values, known: (R, R); returns (weight, field) as
    _local_plane's, (R, R)."""
    k = max(1, int(sigma // WATER_WARP_COARSE_SIGMA))
    if k == 1:
        return _local_plane(values, known.astype(np.float64), sigma)
    r, c = known.shape
    pr, pc = -r % k, -c % k
    m = np.pad(known.astype(np.float64), ((0, pr), (0, pc)))
    v = np.pad(np.where(known, values, 0.0), ((0, pr), (0, pc)))
    shape = (m.shape[0] // k, k, m.shape[1] // k, k)
    share = m.reshape(shape).mean(axis=(1, 3))
    mean = v.reshape(shape).sum(axis=(1, 3)) / np.maximum(m.reshape(shape).sum(axis=(1, 3)), 1e-12)
    weight, field = _local_plane(mean, share, sigma / k)
    # A coarse cell's center lies at (k - 1) / 2 fine cells into its block.
    rows, cols = np.meshgrid((np.arange(r) - (k - 1) / 2) / k, (np.arange(c) - (k - 1) / 2) / k, indexing="ij")
    back = [ndimage.map_coordinates(a, [rows, cols], order=1, mode="nearest") for a in (weight, field)]
    return back[0], back[1]


def _local_plane(values: np.ndarray, known: np.ndarray, sigma: float) -> tuple[np.ndarray, np.ndarray]:
    """First-order normalized convolution: at every cell, the plane that fits the
    known values best under a Gaussian weight (sigma cells) around it, evaluated
    there; a plain weighted mean where the known cells are too few or in a line.
    Unlike the mean, the plane carries a sloping field out to the known cells'
    border and past it without pulling it towards their inside.

    Parameters
    ----------
    values : (R, R) float64
        The field, read where `known` > 0.
    known : (R, R) float64
        Each cell's weight in [0, 1] (the share of it that is known).
    sigma : float
        The Gaussian's sigma, cells.

    Returns
    -------
    weight : (R, R) float64
        The Gaussian's weight on known cells at each cell (1 inside a known region).
    field : (R, R) float64
        The plane's value, 0 where no known cell has weight.
    """
    m = known
    rows, cols = np.indices(known.shape, dtype=np.float64)

    def g(a: np.ndarray) -> np.ndarray:
        return ndimage.gaussian_filter(a, sigma, mode="constant")

    v = np.where(m > 0, values * m, 0.0)
    s0, sr, sc = g(m), g(m * rows), g(m * cols)
    srr, src, scc = g(m * rows * rows), g(m * rows * cols), g(m * cols * cols)
    f0, fr, fc = g(v), g(v * rows), g(v * cols)
    # Moments about each cell itself (the plane's value there is its intercept).
    mr, mc = sr - rows * s0, sc - cols * s0
    mrr = srr - 2 * rows * sr + rows * rows * s0
    mrc = src - rows * sc - cols * sr + rows * cols * s0
    mcc = scc - 2 * cols * sc + cols * cols * s0
    gr, gc = fr - rows * f0, fc - cols * f0
    # The plane's intercept by Cramer's rule on the symmetric 3 x 3 normal equations.
    minor = mrr * mcc - mrc * mrc
    det = s0 * minor - mr * (mr * mcc - mrc * mc) + mc * (mr * mrc - mrr * mc)
    num = f0 * minor - mr * (gr * mcc - mrc * gc) + mc * (gr * mrc - mrr * gc)
    mean = f0 / np.maximum(s0, 1e-12)
    # Well posed where the known cells spread over more than a line in the window.
    ok = (s0 > 1e-6) & (np.abs(det) > 1e-6 * np.maximum(s0, 1e-12) ** 3 * sigma ** 4)
    field = np.where(ok, num / np.where(ok, det, 1.0), mean)
    return s0, np.where(s0 > 1e-12, field, 0.0)


def _level_cells(mask: np.ndarray, visible: np.ndarray | None) -> np.ndarray:
    """The vertices of a water body (bool mask) that give its level: its interior
    (WATER_LEVEL_ERODE_CELLS in from the shore, unless that leaves fewer than
    WATER_LEVEL_MIN_VERTICES), seen ones only where at least that many are."""
    inner = ndimage.binary_erosion(mask, iterations=WATER_LEVEL_ERODE_CELLS)
    use = inner if inner.sum() >= WATER_LEVEL_MIN_VERTICES else mask
    if visible is not None and (use & visible).sum() >= WATER_LEVEL_MIN_VERTICES:
        use = use & visible
    return use


def dry_hidden_banks(class_idx: np.ndarray, water_class: int, heights_m: np.ndarray, visible: np.ndarray,
                     tolerance_mad: float = 3.0, min_tolerance_m: float = 0.05) -> np.ndarray:
    """Hidden vertices labelled water whose filled ground lies above their body's
    level, relabelled as their nearest visible land.

    A hidden vertex takes the label of its nearest visible one, so the back slope
    of a ridge that falls to a lake took the lake's label, and extract_water would
    carve it under the water; but water lies only where the ground is below its
    level. The level is extract_water's (the median of the body's seen interior).

    Parameters
    ----------
    class_idx : (R, R) uint8
        Terrain class per vertex.
    water_class : int
        The water class's index.
    heights_m : (R, R) float64
        Heights, meters, hidden ground filled.
    visible : (R, R) bool
        Vertices the image sees.
    tolerance_mad : float
        "Above" is by more than this many robust deviations (1.4826 MAD) of the
        body's seen heights around its level...
    min_tolerance_m : float
        ...and by at least this, meters.

    Returns
    -------
    (R, R) uint8
        class_idx, relabelled (the same array where nothing changes).
    """
    water = class_idx == water_class
    hidden_water = water & ~visible
    land = visible & ~water
    if not hidden_water.any() or not land.any():
        return class_idx
    labels, n = ndimage.label(water)
    dry = np.zeros_like(water)
    for comp_id, (rows_sl, cols_sl) in enumerate(ndimage.find_objects(labels), start=1):
        box = (slice(max(rows_sl.start - _MARGIN, 0), rows_sl.stop + _MARGIN),
               slice(max(cols_sl.start - _MARGIN, 0), cols_sl.stop + _MARGIN))
        mask = labels[box] == comp_id
        if not (mask & hidden_water[box]).any():
            continue
        seen = _level_cells(mask, visible[box]) & visible[box]
        if seen.sum() < WATER_LEVEL_MIN_VERTICES:  # a body seen nowhere has no measured level
            continue
        h = heights_m[box][seen]
        level = float(np.median(h))
        tol = max(tolerance_mad * 1.4826 * float(np.median(np.abs(h - level))), min_tolerance_m)
        dry[box] |= mask & hidden_water[box] & (heights_m[box] > level + tol)
    if not dry.any():
        return class_idx
    import cv2

    # The nearest visible land vertex (Voronoi labels rank the zero cells in raster order).
    _, voronoi = cv2.distanceTransformWithLabels((~land).astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_5,
                                                 labelType=cv2.DIST_LABEL_PIXEL)
    out = class_idx.copy()
    out[dry] = class_idx.reshape(-1)[np.flatnonzero(land)[voronoi[dry] - 1]]
    return out


def _outline(mask: np.ndarray, grid: TerrainGrid, row0: int = 0, col0: int = 0) -> list[tuple[float, float]]:
    """Outer boundary of a region as a simplified polygon [x, z], counter-clockwise
    seen from above (positive shoelace area in x, z); mask's [0, 0] is the grid's
    vertex [row0, col0]."""
    padded = np.pad(mask.astype(np.float64), 1)
    contours = measure.find_contours(padded, 0.5)
    if not contours:
        return []
    full = max(contours, key=len)
    # Simplify (Douglas-Peucker, WATER_OUTLINE_TOLERANCE_CELLS), unless that collapses a small body; a
    # degenerate outline is dropped. OpenCV's: skimage's approximate_polygon imports
    # scipy.signal and scipy.stats on first use, which is slow.
    ring = full[:-1] if len(full) > 1 and np.array_equal(full[0], full[-1]) else full
    simple = cv2.approxPolyDP(ring.astype(np.float32).reshape(-1, 1, 2), WATER_OUTLINE_TOLERANCE_CELLS, True).reshape(-1, 2).astype(np.float64)
    for contour in (simple, full):
        rows = np.clip(contour[:, 0] - 1.0 + row0, 0, grid.resolution - 1)
        cols = np.clip(contour[:, 1] - 1.0 + col0, 0, grid.resolution - 1)
        xs, zs = grid.to_world(rows, cols)
        if len(xs) > 1 and np.allclose([xs[0], zs[0]], [xs[-1], zs[-1]]):
            xs, zs = xs[:-1], zs[:-1]
        area = 0.5 * (np.dot(xs, np.roll(zs, -1)) - np.dot(zs, np.roll(xs, -1)))
        if len(xs) >= 3 and abs(area) > 1e-3:  # m^2; survives the 4-decimal rounding of the manifest
            if area < 0:
                xs, zs = xs[::-1], zs[::-1]
            return [(float(x), float(z)) for x, z in zip(xs, zs)]
    return []
