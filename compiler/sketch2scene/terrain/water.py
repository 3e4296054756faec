"""Water bodies: connected water regions -> level, outline polygon, carved lake bed."""
from __future__ import annotations

import cv2
import numpy as np
from scipy import ndimage
from skimage import measure

from ..bundle.model import WaterBody
from ..defaults import (WATER_BED_BELOW_LEVEL_M, WATER_LEVEL_ERODE_CELLS, WATER_LEVEL_MIN_VERTICES,
                        WATER_OUTLINE_TOLERANCE_CELLS, TerrainOptions)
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
    labels, n = ndimage.label(water)
    cell_area = (grid.size_x_m / (grid.resolution - 1)) * (grid.size_z_m / (grid.resolution - 1))
    bodies: list[WaterBody] = []
    if n == 0:
        return heights, bodies
    sizes = np.bincount(labels.reshape(-1), minlength=n + 1)[1:]  # cells per body
    boxes = ndimage.find_objects(labels)
    for k in np.argsort(-sizes, kind="stable"):
        comp_id = k + 1
        area = float(sizes[k]) * cell_area
        if area < opts.min_water_area_m2:
            continue
        # Work on the body's bounding box plus a margin wider than the erosion: every
        # step below sees the same cells it would on the whole grid.
        rows_sl, cols_sl = boxes[k]
        box = (slice(max(rows_sl.start - _MARGIN, 0), rows_sl.stop + _MARGIN),
               slice(max(cols_sl.start - _MARGIN, 0), cols_sl.stop + _MARGIN))
        mask = labels[box] == comp_id
        use = _level_cells(mask, None if visible is None else visible[box])
        level = float(np.median(heights_m[box][use]))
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
