"""Simple polygons on a plane: triangulation (mapbox's earcut, C++) and rasterisation
onto a grid of points."""
from __future__ import annotations

import numpy as np


def triangulate(points_xz: np.ndarray) -> np.ndarray:
    """Triangles of a simple polygon, wound to face up in the Unity frame.

    Parameters
    ----------
    points_xz : (N, 2) float
        The outline's [x, z] points in meters, either orientation, not closed.

    Returns
    -------
    (T, 3) int64
        Indices into `points_xz`, each triangle wound so that in the Unity frame
        cross(b - a, c - a) points up (+Y): clockwise in (x, z). Fewer than 3
        points or a degenerate outline give no triangles.
    """
    import mapbox_earcut

    pts = np.ascontiguousarray(points_xz, dtype=np.float64).reshape(-1, 2)
    if len(pts) < 3:
        return np.empty((0, 3), np.int64)
    tris = mapbox_earcut.triangulate_float64(pts, np.array([len(pts)], dtype=np.uint32)).astype(np.int64).reshape(-1, 3)
    a, b, c = pts[tris[:, 0]], pts[tris[:, 1]], pts[tris[:, 2]]
    ccw = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]) > 0
    tris[ccw] = tris[ccw][:, [0, 2, 1]]
    return tris


def polygon_mask(rows: np.ndarray, cols: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """The grid points inside a polygon or on its outline.

    Parameters
    ----------
    rows, cols : (N,) float
        The polygon's vertices in continuous grid coordinates (point [i, j] of the
        grid is at row i, column j), either orientation.
    shape : (H, W)
        The grid.

    Returns
    -------
    (H, W) bool
        True at every point [i, j] inside the polygon or on it (skimage's
        crossing-number test), clipped to the grid.

    Notes
    -----
    The crossing test decides only the points near the outline (within two cells
    of the pixels OpenCV's polyline draws): farther in, OpenCV's scanline fill
    decides, which is the same there. So the cost grows with the outline's length
    and the box's area, not their product (skimage tests every point of the box
    against every edge: a river across a 2049 grid is billions of tests).
    """
    import cv2
    from skimage.measure import points_in_poly

    rows, cols = np.asarray(rows, np.float64).ravel(), np.asarray(cols, np.float64).ravel()
    h, w = shape
    mask = np.zeros(shape, bool)
    if len(rows) < 3 or not (np.isfinite(rows).all() and np.isfinite(cols).all()):
        return mask
    pad = 3  # the window reaches past the grid, so that edges just outside it are in the band
    r0, r1 = max(int(np.floor(rows.min())) - 2, -pad), min(int(np.ceil(rows.max())) + 3, h + pad)
    c0, c1 = max(int(np.floor(cols.min())) - 2, -pad), min(int(np.ceil(cols.max())) + 3, w + pad)
    if r0 >= min(r1, h) or c0 >= min(c1, w) or r1 <= 0 or c1 <= 0:
        return mask
    vertices = np.rint(np.column_stack([cols - c0, rows - r0]) * 256).astype(np.int32)
    fill = np.zeros((r1 - r0, c1 - c0), np.uint8)
    cv2.fillPoly(fill, [vertices], 1, lineType=cv2.LINE_8, shift=8)
    edge = np.zeros_like(fill)
    cv2.polylines(edge, [vertices], True, 1, 1, cv2.LINE_8, 8)
    band = cv2.dilate(edge, np.ones((5, 5), np.uint8)).astype(bool)
    window = fill.astype(bool) & ~band
    br, bc = np.nonzero(band)
    inside = points_in_poly(np.column_stack([br + r0, bc + c0]).astype(np.float64), np.column_stack([rows, cols]))
    window[br[inside], bc[inside]] = True
    gr0, gr1, gc0, gc1 = max(r0, 0), min(r1, h), max(c0, 0), min(c1, w)
    mask[gr0:gr1, gc0:gc1] = window[gr0 - r0:gr1 - r0, gc0 - c0:gc1 - c0]
    return mask


def polygon_cover(rows: np.ndarray, cols: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """The grid points a scanline fill of a polygon covers (OpenCV's fillPoly,
    vertices with 8 fractional bits): the points inside and those the outline
    passes within about half a cell of, in time linear in the rows and vertices
    (polygon_mask tests every point of the box against every edge).

    Parameters
    ----------
    rows, cols : (N,) float
        Vertices in continuous grid coordinates, either orientation.
    shape : (H, W)
        The grid.

    Returns
    -------
    (H, W) bool
    """
    import cv2

    inside = np.zeros(shape, np.uint8)
    vertices = np.rint(np.column_stack([cols, rows]) * 256).astype(np.int32)
    cv2.fillPoly(inside, [vertices], 1, lineType=cv2.LINE_8, shift=8)
    return inside.astype(bool)
