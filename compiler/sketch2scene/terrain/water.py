"""Water bodies: connected water regions -> level, outline polygon, carved lake bed."""
from __future__ import annotations

import cv2
import numpy as np
from scipy import ndimage
from skimage import measure

from ..bundle.model import WaterBody
from ..defaults import TerrainOptions
from .filters import distance_cells
from .grid import TerrainGrid

_MARGIN = 3  # cells around a water body's bounding box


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
        Vertices the image sees; the level is taken from them where a body has 8.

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
        inner = ndimage.binary_erosion(mask, iterations=2)
        use = inner if inner.sum() >= 8 else mask
        if visible is not None and (use & visible[box]).sum() >= 8:
            use = use & visible[box]
        level = float(np.median(heights_m[box][use]))
        dist_m = distance_cells(mask) * grid.cell_m  # to the shore
        ramp = np.clip(dist_m / max(opts.shore_width_m, 1e-6), 0.0, 1.0)
        ramp = ramp * ramp * (3 - 2 * ramp)  # smoothstep: no kink at the shore
        bed = level - 0.05 - opts.water_depth_m * ramp
        region = heights[box]
        region[mask] = np.minimum(region[mask], bed[mask])
        outline = _outline(mask, grid, box[0].start, box[1].start)
        if len(outline) < 3:
            continue
        bodies.append(WaterBody(id=f"water_{len(bodies)}", level_m=level, outline_m=outline, area_m2=area))
    return heights, bodies


def _outline(mask: np.ndarray, grid: TerrainGrid, row0: int = 0, col0: int = 0) -> list[tuple[float, float]]:
    """Outer boundary of a region as a simplified polygon [x, z], counter-clockwise
    seen from above (positive shoelace area in x, z); mask's [0, 0] is the grid's
    vertex [row0, col0]."""
    padded = np.pad(mask.astype(np.float64), 1)
    contours = measure.find_contours(padded, 0.5)
    if not contours:
        return []
    full = max(contours, key=len)
    # Simplify (Douglas-Peucker, half a cell), unless that collapses a small body; a
    # degenerate outline is dropped. OpenCV's: skimage's approximate_polygon imports
    # scipy.signal and scipy.stats on first use, which is slow.
    ring = full[:-1] if len(full) > 1 and np.array_equal(full[0], full[-1]) else full
    simple = cv2.approxPolyDP(ring.astype(np.float32).reshape(-1, 1, 2), 0.5, True).reshape(-1, 2).astype(np.float64)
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
