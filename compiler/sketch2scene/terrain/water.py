"""Water bodies: connected water regions -> level, outline polygon, carved lake bed."""
from __future__ import annotations

import numpy as np
from scipy import ndimage
from skimage import measure

from ..bundle.model import WaterBody
from ..defaults import TerrainOptions
from .grid import TerrainGrid


def extract_water(heights_m: np.ndarray, water: np.ndarray, grid: TerrainGrid, opts: TerrainOptions,
                  visible: np.ndarray | None = None) -> tuple[np.ndarray, list[WaterBody]]:
    """Water bodies of the boolean vertex mask `water` (R, R), and the heights with
    each lake bed lowered below its level (smoothly from the shore to water_depth).

    The level is the median height of the body's visible, interior vertices (the depth
    map sees the water surface itself, which is level)."""
    heights = heights_m.copy()
    labels, n = ndimage.label(water)
    cell_area = (grid.size_x_m / (grid.resolution - 1)) * (grid.size_z_m / (grid.resolution - 1))
    bodies: list[WaterBody] = []
    if n == 0:
        return heights, bodies
    sizes = ndimage.sum_labels(np.ones_like(labels), labels, index=np.arange(1, n + 1))
    for k in np.argsort(-sizes, kind="stable"):
        comp_id = k + 1
        area = float(sizes[k]) * cell_area
        if area < opts.min_water_area_m2:
            continue
        mask = labels == comp_id
        inner = ndimage.binary_erosion(mask, iterations=2)
        use = inner if inner.sum() >= 8 else mask
        if visible is not None and (use & visible).sum() >= 8:
            use = use & visible
        level = float(np.median(heights_m[use]))
        # Distance to the shore, computed on the body's bounding box only.
        rows, cols = np.nonzero(mask)
        box = (slice(max(rows.min() - 1, 0), rows.max() + 2), slice(max(cols.min() - 1, 0), cols.max() + 2))
        sub = mask[box]
        dist_m = ndimage.distance_transform_edt(sub) * grid.cell_m
        ramp = np.clip(dist_m / max(opts.shore_width_m, 1e-6), 0.0, 1.0)
        ramp = ramp * ramp * (3 - 2 * ramp)  # smoothstep: no kink at the shore
        bed = level - 0.05 - opts.water_depth_m * ramp
        region = heights[box]
        region[sub] = np.minimum(region[sub], bed[sub])
        outline = _outline(mask, grid)
        if len(outline) < 3:
            continue
        bodies.append(WaterBody(id=f"water_{len(bodies)}", level_m=level, outline_m=outline, area_m2=area))
    return heights, bodies


def _outline(mask: np.ndarray, grid: TerrainGrid) -> list[tuple[float, float]]:
    """Outer boundary of a region as a simplified polygon [x, z], counter-clockwise
    seen from above (positive shoelace area in x, z)."""
    padded = np.pad(mask.astype(np.float64), 1)
    contours = measure.find_contours(padded, 0.5)
    if not contours:
        return []
    full = max(contours, key=len)
    # Simplify, unless that collapses a small body; a degenerate outline is dropped.
    for contour in (measure.approximate_polygon(full, tolerance=0.5), full):
        rows = np.clip(contour[:, 0] - 1.0, 0, grid.resolution - 1)
        cols = np.clip(contour[:, 1] - 1.0, 0, grid.resolution - 1)
        xs, zs = grid.to_world(rows, cols)
        if len(xs) > 1 and np.allclose([xs[0], zs[0]], [xs[-1], zs[-1]]):
            xs, zs = xs[:-1], zs[:-1]
        area = 0.5 * (np.dot(xs, np.roll(zs, -1)) - np.dot(zs, np.roll(xs, -1)))
        if len(xs) >= 3 and abs(area) > 1e-3:  # m^2; survives the 4-decimal rounding of the manifest
            if area < 0:
                xs, zs = xs[::-1], zs[::-1]
            return [(float(x), float(z)) for x, z in zip(xs, zs)]
    return []


def rasterize_outline(outline: list[tuple[float, float]], grid: TerrainGrid) -> np.ndarray:
    """Boolean (R, R) vertex mask inside a water outline (for evaluation and previews)."""
    from skimage.draw import polygon

    pts = np.asarray(outline)
    r = grid.resolution - 1
    cols = (pts[:, 0] - grid.x0_m) / grid.size_x_m * r
    rows = (pts[:, 1] - grid.z0_m) / grid.size_z_m * r
    mask = np.zeros((grid.resolution, grid.resolution), bool)
    rr, cc = polygon(rows, cols, mask.shape)
    mask[rr, cc] = True
    return mask
