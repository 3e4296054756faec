"""Object footprints from isometric instance masks.

The paper warps the mask to the ground with a homography (affine for an
orthographic camera), takes the near corner of the mask and the warped box sides,
and assumes objects sit at 45 degrees. We go further:

* Buildings are fitted as boxes: a footprint rectangle (center x, z, yaw, width,
  depth) and a height, whose projected silhouette (the convex hull of its eight
  projected corners) best matches the mask. The ground height comes from the
  terrain under the footprint. The fit starts from the paper's construction (the
  mask's lower boundary unprojected onto the ground with the basemap depth gives
  the two near sides, hence yaw and side lengths) and refines all six parameters
  on a soft silhouette loss. Pixels covered by other instances, or by ground in
  front of the building (below an occlusion edge under it), are treated as
  unknown, so an occluded building is not shrunk to its visible part.
* Trees: the trunk base is the mask's lowest point unprojected with the basemap
  depth; height from the vertical extent (a vertical segment of H meters spans
  H cos(e) / s pixels); crown width from the mask's width.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy import optimize

from ..defaults import (
    BOX_EDGE_ON_ASPECT,
    BOX_EXPLORE_MAX_EVALS,
    BOX_EXPLORE_SAMPLES,
    BOX_EXPLORE_TOL,
    BOX_FIT_PAD_MIN_PX,
    BOX_FIT_PAD_SHARE,
    BOX_FIT_SOFTNESS_PX,
    BOX_MIN_HEIGHT_M,
    BOX_MIN_SIDE_M,
    BOX_POLISH_MAX_EVALS,
    BOX_POLISH_SAMPLES,
    BOX_POLISH_TOL,
    BOX_ROOF_LOSS_WEIGHT,
    BOX_START_TURN_RAD,
    BOX_YAW_PARAM_SCALE,
    BOX_YAW_SEARCH_DEG,
    BOX_YAW_SEARCH_PAD_M,
    DEPTH_NEAR_COLUMNS,
    OCCLUSION_STEP_LEVELS,
    OCCLUSION_STEP_NEIGHBOURS,
    ROOF_MIN_CONTRAST_SRGB,
    ROOF_MIN_MASK_PX,
    TREE_CROWN_ROW_SHARE,
    TREE_TRUNK_WIDTH_DIV,
)
from ..geometry.camera import OrthoCamera
from ..terrain.compile import GroundSampler
from ..terrain.kernels import ground_at


@dataclass
class BoxEstimate:
    """A building's fitted box: footprint center, yaw and sides, height and base
    height (meters, radians, Unity frame), and how well its silhouette covers the mask."""

    center_m: tuple[float, float]  # x, z
    yaw_rad: float  # Unity yaw about +Y: local x -> (cos, -sin) in (x, z)
    width_m: float  # along local x
    depth_m: float  # along local z
    height_m: float
    base_y_m: float
    iou: float  # fitted silhouette vs mask (visible part)

    def corners(self) -> list[tuple[float, float]]:
        """Footprint corners [x, z] in meters, counter-clockwise seen from above."""
        return box_corners(self.center_m[0], self.center_m[1], self.yaw_rad, self.width_m, self.depth_m)


@dataclass
class TreeEstimate:
    """A tree read from its mask: the foot (x, y, z) on the ground, height and crown
    width (meters), and where in the image its foot was taken from."""

    base_m: tuple[float, float, float]
    height_m: float
    crown_width_m: float
    trunk_gap_rows: float | None = None  # image rows from the crown's lower edge to the foot, where the trunk is seen
    foot_below_top_rows: float = 0.0  # image rows from the tree's top edge to the foot used
    crown_rows: float = 0.0  # image rows from the tree's top edge to the crown's lower edge


def box_corners(cx: float, cz: float, yaw: float, w: float, d: float) -> list[tuple[float, float]]:
    """Footprint corners [x, z], counter-clockwise seen from above."""
    c, s = math.cos(yaw), math.sin(yaw)
    local = ((-w / 2, -d / 2), (w / 2, -d / 2), (w / 2, d / 2), (-w / 2, d / 2))
    pts = [(cx + c * dx + s * dz, cz - s * dx + c * dz) for dx, dz in local]
    area = sum(pts[i][0] * pts[(i + 1) % 4][1] - pts[(i + 1) % 4][0] * pts[i][1] for i in range(4))
    return pts if area > 0 else pts[::-1]


@njit(inline="always")
def _outward_normals(hull):
    """Unit outward normals (nx, ny) of the edges of a counter-clockwise hull (V, 2):
    (ey, -ex) / |e|, returned as (ey / |e|, ex / |e|)."""
    n_edges = hull.shape[0]
    nx, ny = np.empty(n_edges), np.empty(n_edges)
    for e in range(n_edges):
        ex, ey = hull[(e + 1) % n_edges, 0] - hull[e, 0], hull[(e + 1) % n_edges, 1] - hull[e, 1]
        norm = math.hypot(ex, ey)
        if norm == 0.0:
            norm = 1e-12
        nx[e], ny[e] = ey / norm, ex / norm
    return nx, ny


@njit(inline="always")
def _coverage_at(hull, nx, ny, x, y, softness):
    """Logistic of the max-of-edges signed distance of point (x, y) to the hull."""
    sd = -np.inf
    for e in range(hull.shape[0]):
        sd = max(sd, (x - hull[e, 0]) * nx[e] - (y - hull[e, 1]) * ny[e])
    return 1.0 / (1.0 + math.exp(min(max(sd / softness, -30.0), 30.0)))


@njit(cache=True)
def _soft_coverage(hull, px, py, softness=BOX_FIT_SOFTNESS_PX):
    """Smooth inside-ness in 0..1 of pixel centers (N,) for a convex polygon: a
    logistic of the max-of-edges signed distance (exact inside, a lower bound
    outside). Its long tails give the optimizer a gradient from far off."""
    nx, ny = _outward_normals(hull)
    out = np.empty(px.shape[0])
    for i in range(px.shape[0]):
        out[i] = _coverage_at(hull, nx, ny, px[i], py[i], softness)
    return out


@njit(cache=True, nogil=True)
def _coverage_error(hull, px, py, softness, weight, target):
    """sum(weight * (_soft_coverage(hull, px, py) - target)^2) in one pass over the
    pixels (N,), without the temporaries: the box fit evaluates it thousands of times."""
    nx, ny = _outward_normals(hull)
    total = 0.0
    for i in range(px.shape[0]):
        diff = _coverage_at(hull, nx, ny, px[i], py[i], softness) - target[i]
        total += weight[i] * diff * diff
    return total


@njit(inline="always")
def _hull_into(xs, ys, n, out):
    """Convex hull of the points (xs[i], ys[i]), i < n, into out (>= 2n, 2), counter-
    clockwise; returns its vertex count. The monotone chain of
    geometry.planar.convex_hull, step for step (same vertices, same order)."""
    order = np.arange(n)
    for i in range(1, n):  # insertion sort by (x, y), as sorted() on tuples
        j = i
        while j > 0 and (xs[order[j - 1]] > xs[order[j]]
                         or (xs[order[j - 1]] == xs[order[j]] and ys[order[j - 1]] > ys[order[j]])):
            order[j - 1], order[j] = order[j], order[j - 1]
            j -= 1
    chain = np.empty((n, 2))
    m = 0
    for half in range(2):
        k = 0
        for t in range(n):
            i = order[t] if half == 0 else order[n - 1 - t]
            x, y = xs[i], ys[i]
            while k >= 2 and ((chain[k - 1, 0] - chain[k - 2, 0]) * (y - chain[k - 2, 1])
                              - (chain[k - 1, 1] - chain[k - 2, 1]) * (x - chain[k - 2, 0])) <= 0:
                k -= 1
            chain[k, 0], chain[k, 1] = x, y
            k += 1
        for t in range(k - 1):  # each half without its last point
            out[m, 0], out[m, 1] = chain[t, 0], chain[t, 1]
            m += 1
    return m


@njit(cache=True, nogil=True)
def _silhouette_into(params, center, right, up, pixel_m, width_px, height_px, heights_m, x0_m, z0_m, size_x_m,
                     size_z_m, hull, roof_hull):
    """The box (cx, cz, yaw, w, d, h) seen by the camera: the hull of its eight
    projected corners into hull (16, 2) and of its roof into roof_hull (8, 2), in
    image coordinates with y up (counter-clockwise). Returns (vertices of hull, of
    roof_hull, base height). The walls show down to the ground at each corner (on
    a slope the uphill foot is higher than the base); the roof is h above the
    lowest foot."""
    cx, cz, yaw, w, d, h = params[0], params[1], params[2], abs(params[3]), abs(params[4]), abs(params[5])
    c, s = math.cos(yaw), math.sin(yaw)
    xs, ys = np.empty(8), np.empty(8)
    px, pz, feet = np.empty(4), np.empty(4), np.empty(4)
    base = np.inf
    for i in range(4):  # footprint corners, as box_corners (the hull does not need their order)
        dx = w / 2 if i == 1 or i == 2 else -w / 2
        dz = d / 2 if i >= 2 else -d / 2
        px[i], pz[i] = cx + c * dx + s * dz, cz - s * dx + c * dz
        feet[i] = ground_at(heights_m, x0_m, z0_m, size_x_m, size_z_m, px[i], pz[i])
        base = min(base, feet[i])
    for i in range(8):
        y = feet[i] if i < 4 else base + h
        qx, qy, qz = px[i % 4] - center[0], y - center[1], pz[i % 4] - center[2]
        xs[i] = (qx * right[0] + qy * right[1] + qz * right[2]) / pixel_m + width_px / 2 - 0.5
        ys[i] = -(height_px / 2 - 0.5 - (qx * up[0] + qy * up[1] + qz * up[2]) / pixel_m)
    n_hull = _hull_into(xs, ys, 8, hull)
    n_roof = _hull_into(xs[4:], ys[4:], 4, roof_hull)
    return n_hull, n_roof, base


@njit(cache=True, nogil=True)
def _box_loss(z, scale, center, right, up, pixel_m, width_px, height_px, heights_m, x0_m, z0_m, size_x_m, size_z_m,
              px, py, softness, weight, target, roof_px, roof_py, roof_weight, roof_target, roof_share):
    """The box fit's loss at scaled parameters z: silhouette coverage error over the
    window's pixels, plus roof_share (BOX_ROOF_LOSS_WEIGHT: an argument, not a
    global the kernel cache would keep) times the roof's over the mask's pixels
    (roof arrays empty: no roof cue). One compiled call per evaluation: the fit makes thousands."""
    hull, roof_hull = np.empty((16, 2)), np.empty((8, 2))
    n_hull, n_roof, _ = _silhouette_into(z * scale, center, right, up, pixel_m, width_px, height_px, heights_m, x0_m,
                                         z0_m, size_x_m, size_z_m, hull, roof_hull)
    total = _coverage_error(hull[:n_hull], px, py, softness, weight, target)
    if roof_px.shape[0]:
        total += roof_share * _coverage_error(roof_hull[:n_roof], roof_px, roof_py, softness, roof_weight, roof_target)
    return total


def _view_args(cam: OrthoCamera, ground: GroundSampler) -> tuple:
    """The camera and the terrain as the compiled silhouette takes them."""
    g = ground.grid
    return (np.asarray(cam.center_m, dtype=np.float64), cam.right, cam.up, float(cam.pixel_size_m), float(cam.width_px),
            float(cam.height_px), ground.heights_m, float(g.x0_m), float(g.z0_m), float(g.size_x_m), float(g.size_z_m))


def _silhouette(cam: OrthoCamera, params: np.ndarray, ground: GroundSampler) -> tuple[np.ndarray, np.ndarray, float]:
    """(hull of the whole box, hull of its roof) in image coordinates with y up
    (so hulls are counter-clockwise), and the base height."""
    hull, roof_hull = np.empty((16, 2)), np.empty((8, 2))
    n_hull, n_roof, base = _silhouette_into(np.asarray(params, dtype=np.float64), *_view_args(cam, ground), hull, roof_hull)
    return hull[:n_hull], roof_hull[:n_roof], float(base)


def roof_pixels(mask: np.ndarray, image: np.ndarray | None) -> np.ndarray | None:
    """Which mask pixels look like the roof (top face), or None without a cue.

    The silhouette alone cannot tell a deep low box from a shallow tall one when a
    face points at the camera. The roof can: it is the top of the mask, and its
    shading (normal up) differs from the walls'. Pixels are split by color between the
    mask's top rows (roof) and bottom rows (walls).

    Parameters
    ----------
    mask : (H, W) bool
        One instance's pixels.
    image : (H, W, 3) uint8 or None
        The reference image, sRGB.

    Returns
    -------
    (H, W) bool or None
        The roof's pixels; None without an image, for a mask under ROOF_MIN_MASK_PX
        pixels, or when the top and bottom rows' median colors differ by less than
        ROOF_MIN_CONTRAST_SRGB (Euclidean, 0..255 sRGB).
    """
    if image is None:
        return None
    rows, cols = np.nonzero(mask)
    if len(rows) < ROOF_MIN_MASK_PX:
        return None
    img = image.astype(np.float64)
    top = np.full(mask.shape[1], -1)
    bottom = np.full(mask.shape[1], -1)
    np.maximum.at(bottom, cols, rows)
    top_any = mask.any(axis=0)
    top[top_any] = np.argmax(mask[:, top_any], axis=0)
    near_top = rows <= top[cols] + 1
    near_bottom = rows >= bottom[cols] - 1
    c_roof = np.median(img[rows[near_top], cols[near_top]], axis=0)
    c_wall = np.median(img[rows[near_bottom], cols[near_bottom]], axis=0)
    if np.linalg.norm(c_roof - c_wall) < ROOF_MIN_CONTRAST_SRGB:
        return None
    px = img[rows, cols]
    is_roof = np.linalg.norm(px - c_roof, axis=1) < np.linalg.norm(px - c_wall, axis=1)
    out = np.zeros(mask.shape, bool)
    out[rows[is_roof], cols[is_roof]] = True
    return out


def _near_boundary_points(mask: np.ndarray, depth_m: np.ndarray, cam: OrthoCamera,
                          origin: tuple[int, int] = (0, 0)) -> np.ndarray:
    """Ground (x, z) of the lowest mask pixel of every column (the near sides).

    The ground just below a wall's foot is read there, except in columns where the
    basemap breaks off right below the mask (an occlusion edge, occlusion_steps: a
    crest in front hides the foot, and the ground below it lies tens of meters
    nearer). Those columns are left out while three others remain; else the ground
    behind their lowest pixel, the surface the building stands on, is read instead."""
    rows_any = mask.any(axis=0)
    cols = np.flatnonzero(rows_any)
    bottom = mask.shape[0] - 1 - np.argmax(mask[::-1, cols], axis=0)
    rows = np.minimum(bottom + 1, mask.shape[0] - 1)  # ground just below the wall's foot
    hidden = np.zeros(len(cols), bool)
    below = bottom < mask.shape[0] - 1
    hidden[below] = occlusion_steps(depth_m, cam)[bottom[below], cols[below]]
    seen = ~hidden & np.isfinite(depth_m[rows, cols])
    if seen.sum() >= 3:
        cols, rows = cols[seen], rows[seen]
    else:
        rows = np.where(hidden, bottom, rows)
    d = depth_m[rows, cols]
    ok = np.isfinite(d)
    if ok.sum() < 2:
        return np.empty((0, 2))
    p = cam.unproject(cols[ok] + origin[1], rows[ok] + origin[0], d[ok])
    return p[:, [0, 2]]


def ground_in_front(mask: np.ndarray, depth_m: np.ndarray, cam: OrthoCamera) -> np.ndarray:
    """Pixels where the basemap's ground lies in front of the object, so it may hide
    the object's lower part: in each column, those below the first occlusion edge
    (occlusion_steps) under the mask's lowest pixel (the nearest mask column's,
    in columns beside the mask). The box fit cannot tell there whether the box
    reaches down, as where another instance covers it. Ground that only changes
    steeply (a slope facing away, a cliff facing the camera, noise) is no edge: an
    edge's step is nearer by several level-ground steps and several times the
    steps beside it.

    Parameters
    ----------
    mask : (H, W) bool
        The object's pixels.
    depth_m : (H, W) float64
        The basemap's metric depth along the view, meters, NaN where invalid.
    cam : OrthoCamera

    Returns
    -------
    (H, W) bool
    """
    h, w = mask.shape
    cols = np.flatnonzero(mask.any(axis=0))
    if not len(cols) or h < 2:
        return np.zeros((h, w), bool)
    bottoms = h - 1 - np.argmax(mask[::-1, cols], axis=0)
    nearest = cols[np.clip(np.searchsorted(cols, np.arange(w)), 0, len(cols) - 1)]
    left = cols[np.clip(np.searchsorted(cols, np.arange(w)) - 1, 0, len(cols) - 1)]
    nearest = np.where(np.abs(left - np.arange(w)) < np.abs(nearest - np.arange(w)), left, nearest)
    start = np.zeros(w, int)
    start[cols] = bottoms
    start = start[nearest]  # each column's row to look down from
    steps = occlusion_steps(depth_m, cam)  # (H - 1, W): the step from row r to r + 1
    steps &= np.arange(h - 1)[:, None] >= start[None, :]
    has = steps.any(axis=0)
    first = np.argmax(steps, axis=0)  # the far side's last row above the first edge
    out = has[None, :] & (np.arange(h)[:, None] > first[None, :])
    return out & ~mask


def occlusion_steps(depth_m: np.ndarray, cam: OrthoCamera) -> np.ndarray:
    """Where the basemap's ground breaks off between a row and the next: an occlusion
    edge (_is_occlusion_step: nearer by over OCCLUSION_STEP_LEVELS level-ground steps
    and OCCLUSION_STEP_NEIGHBOURS times the steps beside it in the column).

    Parameters
    ----------
    depth_m : (H, W) float64
        The basemap's metric depth along the view, meters, NaN where invalid.
    cam : OrthoCamera

    Returns
    -------
    (H - 1, W) bool
        True at [r, c] where the step from row r to r + 1 is an occlusion edge; False
        where a step is invalid.
    """
    jump = depth_m[:-1] - depth_m[1:]
    nan_row = np.full((1, jump.shape[1]), np.nan)
    above = np.concatenate([nan_row, jump[:-1]])  # the step into row r
    below = np.concatenate([jump[1:], nan_row])  # the step out of row r + 1
    with np.errstate(invalid="ignore"):
        return _is_occlusion_step(jump, above, below, cam.pixel_size_m / math.tan(cam.elevation_rad))


def _initial_box(mask: np.ndarray, depth_m: np.ndarray, cam: OrthoCamera, ground: GroundSampler,
                 roof: np.ndarray | None = None, origin: tuple[int, int] = (0, 0)) -> np.ndarray | None:
    """(cx, cz, yaw, w, d, h) from the footprint's near sides (the paper's corner
    construction), with the yaw read off the sides instead of assumed: the mask's
    lower boundary, unprojected onto the ground, is an L of the two near sides; the
    yaw that gives it the smallest bounding rectangle aligns with them, and that
    rectangle is the footprint when both sides are in view."""
    g = _near_boundary_points(mask, depth_m, cam, origin)
    if len(g) < 3:
        return None
    best = None
    for yaw in np.radians(np.arange(*BOX_YAW_SEARCH_DEG)):
        ax = np.array([math.cos(yaw), -math.sin(yaw)])
        az = np.array([math.sin(yaw), math.cos(yaw)])
        u, v = g @ ax, g @ az
        area = (np.ptp(u) + BOX_YAW_SEARCH_PAD_M) * (np.ptp(v) + BOX_YAW_SEARCH_PAD_M)
        if best is None or area < best[0]:
            best = (area, yaw, ax, az, u, v)
    _, yaw, ax, az, u, v = best
    w, d = max(float(np.ptp(u)), BOX_MIN_SIDE_M), max(float(np.ptp(v)), BOX_MIN_SIDE_M)
    center = ax * (u.min() + u.max()) / 2 + az * (v.min() + v.max()) / 2
    s, e = cam.pixel_size_m, cam.elevation_rad
    if roof is not None:
        # Every image column crosses a wall over exactly H cos(e) / s pixels.
        cols = np.flatnonzero(mask.any(axis=0))
        wall_px = (mask & ~roof)[:, cols].sum(axis=0)
        roof_px = roof[:, cols].sum(axis=0)
        mid = slice(len(cols) // 4, max(len(cols) * 3 // 4, len(cols) // 4 + 1))
        height = max(float(np.median(wall_px[mid])) * s / math.cos(e), BOX_MIN_HEIGHT_M)
        if min(w, d) < BOX_EDGE_ON_ASPECT * max(w, d):
            # One side seen edge-on: the roof's extent down the image gives the depth.
            h_dir = np.array([math.sin(cam.azimuth_rad), math.cos(cam.azimuth_rad)])
            seen = float(np.median(roof_px[mid])) * s / math.sin(e)
            if w < d:
                w = seen
                center = center + ax * (seen / 2) * np.sign(ax @ h_dir or 1.0)
            else:
                d = seen
                center = center + az * (seen / 2) * np.sign(az @ h_dir or 1.0)
        return np.array([center[0], center[1], yaw, w, d, height])
    # Height: the mask's vertical extent minus the footprint's own projected extent.
    corners = np.array(box_corners(center[0], center[1], yaw, w, d))
    base = float(np.min(ground(corners[:, 0], corners[:, 1])))
    _, fp_rows, _ = cam.project(np.column_stack([corners[:, 0], np.full(4, base), corners[:, 1]]))
    rows = np.flatnonzero(mask.any(axis=1))
    span_px = (rows.max() - rows.min() + 1) - np.ptp(fp_rows)
    height = max(span_px * cam.pixel_size_m / math.cos(cam.elevation_rad), BOX_MIN_HEIGHT_M)
    return np.array([center[0], center[1], yaw, w, d, height])


def fit_pad_px(rows_px: int, cols_px: int) -> int:
    """Pixels around a mask of rows_px x cols_px that the box fit looks at (where
    its silhouette may reach): the window an instance needs (window_margin_px)."""
    return int(max(BOX_FIT_PAD_MIN_PX, BOX_FIT_PAD_SHARE * max(rows_px - 1, cols_px - 1)))


def window_margin_px(rows_px: int, cols_px: int) -> int:
    """Margin around an instance's bounding box (rows_px x cols_px) within which
    fit_box and estimate_tree read, so that they give the same result on a window of
    the image with that margin (clipped at the image's edges) as on the whole image."""
    return fit_pad_px(rows_px, cols_px) + 4


def fit_box(mask: np.ndarray, occluders: np.ndarray, depth_m: np.ndarray, cam: OrthoCamera, ground: GroundSampler,
            image: np.ndarray | None = None, origin: tuple[int, int] = (0, 0)) -> BoxEstimate | None:
    """Fit a box to one instance mask, its roof and wall shading resolving the height-depth ambiguity.

    All four arrays may be a window of the image's arrays whose pixel [0, 0] is image
    pixel `origin`, at least window_margin_px wider than the mask's bounding box on
    each side (or reaching the image's edge): the result is the same as on the whole
    image.

    Parameters
    ----------
    mask : (H, W) bool
        The instance's pixels.
    occluders : (H, W) bool
        Other instances' pixels, where the box may be hidden.
    depth_m : (H, W) float64
        The calibrated basemap depth, meters along the view, NaN where invalid.
    cam : OrthoCamera
    ground : GroundSampler
        The terrain's height at (x, z), meters.
    image : (H, W, 3) uint8, optional
        The reference image, sRGB.
    origin : (int, int)
        The image (row, column) of the arrays' pixel [0, 0].

    Returns
    -------
    BoxEstimate or None
        Center, sides and heights in meters, yaw in radians (Unity frame); None when
        no initial box is found.
    """
    roof = roof_pixels(mask, image)
    init = _initial_box(mask, depth_m, cam, ground, roof, origin)
    if init is None:
        return None
    rows, cols = np.nonzero(mask)
    pad = fit_pad_px(int(np.ptp(rows)) + 1, int(np.ptp(cols)) + 1)
    r0, r1 = max(rows.min() - pad, 0), min(rows.max() + pad + 1, mask.shape[0])
    c0, c1 = max(cols.min() - pad, 0), min(cols.max() + pad + 1, mask.shape[1])
    scale = np.array([1.0, 1.0, BOX_YAW_PARAM_SCALE, 1.0, 1.0, 1.0])
    view = _view_args(cam, ground)

    hidden = occluders | ground_in_front(mask, depth_m, cam)

    def samples(k: int):
        """The loss on every k-th pixel of the window, and its sample arrays."""
        sub = (slice(r0, r1, k), slice(c0, c1, k))
        win = mask[sub].astype(np.float64)
        unknown = hidden[sub] & ~mask[sub]
        weight = np.where(unknown, 0.0, 1.0)
        py, px = np.mgrid[r0:r1:k, c0:c1:k]
        px, py = (px + origin[1]).astype(np.float64), -(py + origin[0]).astype(np.float64)
        px, py, win, weight = (np.ascontiguousarray(a.reshape(-1)) for a in (px, py, win, weight))
        roof_px = roof_py = roof_target = np.empty(0)
        if roof is not None:
            in_flat = win > 0.5
            roof_px, roof_py = px[in_flat], py[in_flat]
            roof_target = np.ascontiguousarray(roof[sub].astype(np.float64).reshape(-1)[in_flat])
        roof_weight = np.ones_like(roof_target)
        softness = BOX_FIT_SOFTNESS_PX * k

        def loss(z: np.ndarray) -> float:
            return _box_loss(z, scale, *view, px, py, softness, weight, win, roof_px, roof_py, roof_weight, roof_target,
                             BOX_ROOF_LOSS_WEIGHT)

        return loss, px, py, win, unknown.reshape(-1), softness

    # Large objects (high-resolution images) are fitted on a strided pixel grid of
    # at most ~BOX_POLISH_SAMPLES across, so the cost per loss evaluation stays
    # bounded; the exploring runs (most of the evaluations) on a coarser one.
    span = max(r1 - r0, c1 - c0)
    k_explore = max(1, int(math.ceil(span / BOX_EXPLORE_SAMPLES)))
    k_fine = max(1, int(math.ceil(span / BOX_POLISH_SAMPLES)))
    loss, px, py, win, unknown, softness = samples(k_fine)
    explore = samples(k_explore)[0] if k_explore != k_fine else loss

    # The rectangle is symmetric under 90-degree turns and the loss has local minima
    # near a face-on view: start from the estimate, its swapped sides, and the
    # estimate turned by +-BOX_START_TURN_RAD; a short run from each, then polish the best.
    cx, cz, yaw0, w0, d0, h0 = init
    starts = [init, np.array([cx, cz, yaw0, d0, w0, h0]),
              np.array([cx, cz, yaw0 + BOX_START_TURN_RAD, w0, d0, h0]),
              np.array([cx, cz, yaw0 - BOX_START_TURN_RAD, w0, d0, h0])]
    runs = [optimize.minimize(explore, st / scale, method="Nelder-Mead",
                              options={"xatol": BOX_EXPLORE_TOL, "fatol": BOX_EXPLORE_TOL, "maxfev": BOX_EXPLORE_MAX_EVALS,
                                       "adaptive": True}) for st in starts]
    first = min(runs, key=lambda r: r.fun)
    best = optimize.minimize(loss, first.x, method="Nelder-Mead",
                             options={"xatol": BOX_POLISH_TOL, "fatol": BOX_POLISH_TOL, "maxfev": BOX_POLISH_MAX_EVALS,
                                      "adaptive": True})
    if loss(first.x) < best.fun:
        best = first
    p = best.x * scale
    cx, cz, yaw, w, d, h = p
    w, d, h = abs(w), abs(d), abs(h)
    # Bring the yaw into [-45, 45) degrees; a quarter turn swaps the sides.
    turns = math.floor((yaw + math.pi / 4) / (math.pi / 2))
    yaw -= turns * math.pi / 2
    if turns % 2:
        w, d = d, w
    hull, _, base = _silhouette(cam, np.array([cx, cz, yaw, w, d, h]), ground)
    pred = _soft_coverage(np.ascontiguousarray(hull, dtype=np.float64), px, py, softness) > 0.5
    vis = ~unknown
    m = win > 0.5
    iou = float((pred & m & vis).sum() / max(((pred | m) & vis).sum(), 1))
    return BoxEstimate((float(cx), float(cz)), float(yaw), float(w), float(d), float(h), base, iou)


def _edge_right_below(depth_m: np.ndarray, row: int, col: int, cam: OrthoCamera) -> bool:
    """Whether the basemap's ground in column col breaks off between `row` and the
    row below it (the step _ground_edge_row calls an occlusion edge; False on the
    image's last row): where a trunk is seen down to `row`, only such an edge can
    hide the rest of it."""
    # _ground_edge_row looks one step past to_row: to_row = row tests row -> row + 1 alone.
    return _ground_edge_row(depth_m, row, row, col, cam) is not None


def _ground_edge_row(depth_m: np.ndarray, row: int, to_row: float, col: int, cam: OrthoCamera) -> int | None:
    """The last row of the basemap's ground in column col that runs on from `row`
    without an occlusion edge towards `to_row` (the row above the first step that is
    not nearer by less than OCCLUSION_STEP_LEVELS times level ground's step); None where the ground
    runs on to `to_row`."""
    last = min(int(np.ceil(to_row)) + 1, depth_m.shape[0] - 1)
    if last <= row:
        return None
    steps = -np.diff(depth_m[row : last + 1, col])
    per_row = cam.pixel_size_m / math.tan(cam.elevation_rad)
    broken = ~(np.isfinite(steps) & (steps > 0) & (steps < OCCLUSION_STEP_LEVELS * per_row))
    return int(row + np.flatnonzero(broken)[0]) if broken.any() else None


def _column_depth(depth_m: np.ndarray, row: int, col: int) -> float:
    """The basemap depth (m) at (row, col), the median of its row's neighbours within
    DEPTH_NEAR_COLUMNS columns where it is invalid; NaN outside the image or without any."""
    if not 0 <= row < depth_m.shape[0]:
        return float("nan")
    d = depth_m[row, col]
    if np.isfinite(d):
        return float(d)
    near = depth_m[row, max(col - DEPTH_NEAR_COLUMNS, 0) : col + DEPTH_NEAR_COLUMNS + 1]
    return float(np.nanmedian(near)) if np.isfinite(near).any() else float("nan")


def _foot_depth(depth_m: np.ndarray, col: int, foot_row: float, cam: OrthoCamera,
                far_row: int | None = None) -> float | None:
    """The ground's depth (m) at image row foot_row (fractional), column col: the
    basemap's ground (the objects removed) of the rows above and below the foot,
    interpolated along the column, or extrapolated by its own step (level ground's,
    s cot e per row, where that is not known) where one of them is not ground.
    Where an occlusion edge lies between them, the foot is taken on the far side's
    surface, the one seen just above it: both that surface's strip down to the crest
    and the ground hidden just behind the crest project there, of the near side
    only its crest, so most trees seen so stand on the far side. With `far_row` (the
    far side's last row above an occlusion edge) and a foot below it, the foot is
    hidden behind the crest: that surface extrapolated by its own step. None where
    there is no ground near col."""
    level = cam.pixel_size_m / math.tan(cam.elevation_rad)  # level ground: depth grows upwards
    if far_row is not None and foot_row >= far_row:
        d0 = _column_depth(depth_m, far_row, col)
        above = _column_depth(depth_m, far_row - 1, col) - d0
        if not np.isfinite(d0):
            return None
        step = above if np.isfinite(above) and 0.0 < above < OCCLUSION_STEP_LEVELS * level else level
        return d0 - (foot_row - far_row) * step
    r0 = int(math.floor(foot_row))
    r1 = r0 + 1
    d0, d1 = _column_depth(depth_m, r0, col), _column_depth(depth_m, r1, col)
    above = _column_depth(depth_m, r0 - 1, col) - d0  # the far side's step per row
    below = d1 - _column_depth(depth_m, r1 + 1, col)
    frac = foot_row - r0
    if not np.isfinite(d0) and not np.isfinite(d1):
        return None
    if not np.isfinite(d1):
        step = above if np.isfinite(above) and 0.0 < above < OCCLUSION_STEP_LEVELS * level else level
        return d0 - frac * step
    if not np.isfinite(d0):
        step = below if np.isfinite(below) and 0.0 < below < OCCLUSION_STEP_LEVELS * level else level
        return d1 + (1.0 - frac) * step
    if _is_occlusion_step(d0 - d1, above, below, level):
        step = above if np.isfinite(above) and 0.0 < above < (d0 - d1) / OCCLUSION_STEP_NEIGHBOURS else level
        return d0 - frac * step
    return d0 + frac * (d1 - d0)


def _is_occlusion_step(jump, above, below, level: float):
    """Whether a column's depth step `jump` (m, the row above minus the row below) is
    an occlusion edge of the ground: several times the steps beside it (`above`,
    `below`, the larger positive one; NaN where unknown) and level ground's `level`.
    A grazing slope's steps are large too, but like their neighbours. Floats or
    arrays of one shape alike (elementwise); False where jump is NaN."""
    with np.errstate(invalid="ignore"):
        beside = np.fmax(np.where(above > 0.0, above, np.nan), np.where(below > 0.0, below, np.nan))
        beside = np.where(np.isfinite(beside), beside, level)
        return (jump > OCCLUSION_STEP_LEVELS * level) & (jump > OCCLUSION_STEP_NEIGHBOURS * beside)


def estimate_tree(mask: np.ndarray, depth_m: np.ndarray, cam: OrthoCamera, ground: GroundSampler,
                  origin: tuple[int, int] = (0, 0), foot_ratio: float | None = None,
                  foot_below_top_rows: float | None = None,
                  missed_trunk_max_rows: float | None = None) -> TreeEstimate | None:
    """Trunk base, height and crown width from one tree's mask.

    The base is where the view ray through the foot of the trunk meets the ground. A
    trunk narrower than a pixel is often missed by the mask; its foot then lies
    `foot_ratio` times the crown's rows below the tree's top edge (the ratio of
    TreeEstimate.foot_below_top_rows to crown_rows on the trees of the image whose
    trunk is seen: trunks grow with their trees), or, without it, at the crown's edge
    (too far back by the trunk's height over tan(elevation)). The trunks seen are the
    longer ones (a trunk shorter than a row may cover no pixel center below the
    crown), so where they are short a missed trunk reaches at most
    `missed_trunk_max_rows` below the mask. A foot so placed beyond
    an occlusion edge of the ground, its trunk seen down to that edge or not at all,
    goes on behind the crest to that row, on the far side's surface extrapolated (see
    _foot_depth). Across the view the foot is on the mask's axis (its columns' mean),
    between pixel columns where it falls so. A trunk seen down to ground that runs
    on below its last row ends there, whatever the ratio says. Where the foot is
    hidden behind another object, `foot_below_top_rows` places it, across
    continuous ground only; the basemap's depth, the ground with the objects
    removed, is known there.

    Parameters
    ----------
    mask : (H, W) bool
        The tree's pixels; may be a window of the image, as for fit_box.
    depth_m : (H, W) float64
        The basemap's metric depth along the view, meters, NaN where invalid.
    cam : OrthoCamera
    ground : GroundSampler
        The terrain's height at (x, z), meters.
    origin : (int, int)
        The image (row, column) of the arrays' pixel [0, 0].
    foot_ratio : float, optional
        Foot rows below the top edge per crown row, from the trees whose trunk is seen.
    foot_below_top_rows : float, optional
        Image rows from the tree's top edge to its foot, for a foot hidden behind
        another object.
    missed_trunk_max_rows : float, optional
        With foot_ratio: the most rows below the mask's lower edge that a trunk the
        mask missed is put at.

    Returns
    -------
    TreeEstimate or None
        base_m (x, y, z) in meters, Unity frame, height and crown width in meters, and
        the image rows used; None when the basemap's depth gives no ground at the foot
        (_foot_depth).
    """
    rows, cols = np.nonzero(mask)
    bottom = int(rows.max())
    widths = np.bincount(rows - rows.min())
    crown_bottom = int(rows.min() + np.flatnonzero(widths >= TREE_CROWN_ROW_SHARE * widths.max()).max())
    # A trunk is seen when the mask goes on below the crown as a stem 1 / TREE_TRUNK_WIDTH_DIV or less
    # of the crown's width.
    trunk_seen = bottom > crown_bottom and int(widths[bottom - rows.min()]) <= max(1, widths.max() // TREE_TRUNK_WIDTH_DIV)
    foot_row = bottom + 0.5
    top_edge = rows.min() - 0.5
    crown_rows = crown_bottom + 0.5 - top_edge
    low = rows >= bottom - 1
    col = int(np.median(cols[low]))
    far_row = None
    if foot_below_top_rows is not None:
        hidden_row = top_edge + foot_below_top_rows
        # Only across continuous ground: a cliff or a ridge's edge between the mask
        # and the foot row says the foot is not down there.
        if hidden_row > foot_row and _ground_edge_row(depth_m, bottom + 1, hidden_row, col, cam) is None:
            foot_row = hidden_row
    elif foot_ratio is not None and (not trunk_seen or _edge_right_below(depth_m, bottom, col, cam)):
        missed_row = top_edge + foot_ratio * crown_rows
        if not trunk_seen and missed_trunk_max_rows is not None:
            missed_row = min(missed_row, foot_row + missed_trunk_max_rows)
        if missed_row > foot_row:
            edge = _ground_edge_row(depth_m, bottom, missed_row, col, cam)
            if edge is None:
                foot_row = missed_row
            else:
                foot_row, far_row = missed_row, edge
    d = _foot_depth(depth_m, col, foot_row, cam, far_row)
    if d is None:
        return None
    # The foot's ground is read in its pixel column; the trunk's axis lies between
    # columns, where the mask's own columns balance (in image columns: the mean
    # rounds alike on any window).
    axis = float((cols + origin[1]).mean())
    p = cam.unproject(np.array([axis]), np.array([foot_row + origin[0]]), np.array([d]))[0]
    y = float(ground(np.array([p[0]]), np.array([p[2]]))[0])
    height = (foot_row - rows.min() + 0.5) * cam.pixel_size_m / math.cos(cam.elevation_rad)
    # The crown's widest extent is its true diameter (orthographic view). Measure it
    # from the axis (the apex column) on the farther side: a neighbour in front may
    # hide one side, rarely both.
    top = rows <= rows.min() + 1
    cols = cols + origin[1]  # image columns: the mean rounds alike on any window
    apex = float(cols[top].mean())
    half = max(apex - cols.min(), cols.max() - apex) + 0.5
    crown = 2.0 * half * cam.pixel_size_m
    return TreeEstimate((float(p[0]), y, float(p[2])), float(height), crown,
                        float(bottom - crown_bottom) if trunk_seen else None, float(foot_row - top_edge),
                        float(crown_rows))
