"""Isometric depth -> bird's-eye heightfield, without Poisson reconstruction.

An orthographic camera sees each image column as one vertical slice of the world
(geometry.camera). In a slice the visible terrain is a polyline y(t) over the
distance t along the viewing direction, ordered by image row. So a bird's-eye grid
point (x, z) is answered exactly by 1-D interpolation in the two image columns that
bracket it: no meshing, no pinholes. Gathering each column's samples is one pass
(they arrive nearly sorted by t), and each vertex finds its bracket by a short walk
from the previous grid row's answer, so both run in linear time (terrain.kernels).

Where consecutive samples of a slice are far apart in t, the ground between them was
hidden (the far side of a hill): those grid points are left unknown and then filled
by a harmonic membrane solved coarse-to-fine, which is smooth, watertight and meets
the visible terrain without a step.
"""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numba
import numpy as np

from ..defaults import (BACK_SLOPE_HIDDEN_RAMP, BACK_SLOPE_MIN_CELLS, BACK_SLOPE_MIN_SHARE, FILL_BIHARMONIC_SIDE, FILL_MAX_DIRECT_UNKNOWNS,
                        NEAR_EDGE_REACH_GAPS, TerrainOptions, WALL_CONFIRM_ROWS, WALL_DEPTH_SLACK_PER_ROW, WALL_MAX_ROWS,
                        WALL_STEP_RANGE)
from ..geometry.camera import OrthoCamera
from . import kernels


@dataclass
class SliceSamples:
    """Visible terrain samples per image column, sorted by t (terrain.kernels).

    t_m: float64 (W, H + 2), t (distance along h) of the k-th sample of column c at
    [c, k + 1], -inf / +inf sentinels around; y_m: float64 (W, H) its height at
    [c, k]; src: int64 (W, H) its flat pixel index (row * W + col); counts: int64
    (W,) samples per column; extent_xz: [[x_min, z_min], [x_max, z_max]] of all
    samples' ground positions."""

    t_m: np.ndarray
    y_m: np.ndarray
    src: np.ndarray
    counts: np.ndarray
    extent_xz: np.ndarray

    @property
    def width_px(self) -> int:
        """W, image columns."""
        return int(self.counts.shape[0])


@dataclass
class BevSample:
    """Bird's-eye samples at grid vertices: height (NaN where hidden), the flat
    pixel index of the nearest source sample (-1 where hidden) and visibility."""

    height_m: np.ndarray
    source_px: np.ndarray
    visible: np.ndarray


def tile_side_tops(depth_m: np.ndarray, valid: np.ndarray, camera: OrthoCamera, max_rows: int = WALL_MAX_ROWS
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The top pixel of the tile's side wall under each column's lowest terrain pixel: a diorama's
    side shows the height of the tile's edge even where a crest at the edge hides the ground behind
    it.

    A side pixel is the first non-terrain pixel with finite depth within `max_rows`
    below the lowest terrain pixel whose depth is what a wall hanging from the
    tile's edge gives (nearer to the camera than the terrain pixel, or farther by at
    most the wall's own s * tan(e) per row) and that continues down as a wall for
    WALL_CONFIRM_ROWS more rows: not the page behind the diorama.

    Parameters
    ----------
    depth_m : (H, W) float64
        Metric depth along the view of every pixel, meters, NaN where there is none.
    valid : (H, W) bool
        Terrain pixels.
    camera : OrthoCamera
    max_rows : int
        How far below the terrain's lowest pixel the wall's top may be, pixels.

    Returns
    -------
    cols, rows, terrain_rows : (K,) int64
        Per column with a wall: its column, the wall top's row and the row of the
        terrain pixel above it.
    """
    h, w = valid.shape
    has = valid.any(axis=0)
    bottom = h - 1 - np.argmax(valid[::-1, :], axis=0)
    cols = np.arange(w)
    found = np.full(w, -1)
    wall_step_m = camera.pixel_size_m * np.tan(camera.elevation_rad)
    for k in range(1, max_rows + 1):
        r = np.minimum(bottom + k, h - 1)
        d = depth_m[r, cols]
        near_wall = d <= depth_m[bottom, cols] + WALL_DEPTH_SLACK_PER_ROW * k * wall_step_m + camera.pixel_size_m
        side = has & (bottom + k < h) & (found < 0) & ~valid[r, cols] & np.isfinite(d) & near_wall
        found[side] = r[side]
    # A wall's depth grows by s * tan(e) per row down: WALL_CONFIRM_ROWS more rows must show it
    # (a page behind the diorama, whatever depth a model gives it, does not).
    lo_step, hi_step = WALL_STEP_RANGE
    for k in range(1, WALL_CONFIRM_ROWS + 1):
        r0, r1 = np.minimum(found + k - 1, h - 1), np.minimum(found + k, h - 1)
        step = depth_m[r1, cols] - depth_m[r0, cols]
        found[(found + k >= h) | ~(step >= lo_step * wall_step_m) | ~(step <= hi_step * wall_step_m) | valid[r1, cols]] = -1
    ok = found >= 0
    return cols[ok], found[ok], bottom[ok]


def build_slices(camera: OrthoCamera, depth_m: np.ndarray, valid: np.ndarray | None = None) -> SliceSamples:
    """World slice samples of every valid pixel of a metric depth map.

    Parameters
    ----------
    camera : OrthoCamera
    depth_m : (H, W) array_like of float
        Metric depth along the camera's forward, meters.
    valid : (H, W) bool, optional
        The pixels to use; None: every finite one.

    Returns
    -------
    SliceSamples
        Per image column, the samples' t and heights y in meters (Unity frame), sorted by t.
    """
    depth = np.asarray(depth_m, dtype=np.float64)
    if valid is not None:
        depth = np.where(valid, depth, np.nan)
    h, w = depth.shape
    t_m, y_m = np.empty((w, h + 2)), np.empty((w, h))
    src = np.empty((w, h), dtype=np.int64)
    counts = np.empty(w, dtype=np.int64)
    extent = np.empty(((w + 63) // 64, 4))
    e = camera.elevation_rad
    # Ground x and z as offset + X * right + Y * up + d * forward.
    basis = np.stack([np.asarray(camera.center_m, dtype=np.float64), camera.right, camera.up, camera.forward], axis=1)
    kernels.build_columns(depth, np.sin(e), np.cos(e), float(camera.center_m[1]), float(camera.pixel_size_m),
                          np.ascontiguousarray(basis[0]), np.ascontiguousarray(basis[2]), t_m, y_m, src, counts, extent)
    extent_xz = np.array([extent[:, :2].min(axis=0), extent[:, 2:].max(axis=0)])
    return SliceSamples(t_m, y_m, src, counts, extent_xz)


def sample_bev(s: SliceSamples, camera: OrthoCamera, xs_m: np.ndarray, zs_m: np.ndarray, max_gap_m: float) -> BevSample:
    """Sample the visible terrain at the grid vertices (zs_m[i], xs_m[j]) by 1-D interpolation in
    the two image columns that bracket each.

    Parameters
    ----------
    s : SliceSamples
        build_slices of the camera's depth map (ValueError if its width differs).
    camera : OrthoCamera
    xs_m : (R_x,) array_like of float
        The grid's x, meters, Unity frame.
    zs_m : (R_z,) array_like of float
        The grid's z, meters.
    max_gap_m : float
        Samples of a slice farther apart than this in t leave the ground between them
        hidden, meters.

    Returns
    -------
    BevSample
        height_m float64 (R_z, R_x) meters (NaN where hidden), source_px int64
        (R_z, R_x) (-1 where hidden), visible bool (R_z, R_x).
    """
    if camera.width_px != s.width_px:
        raise ValueError(f"camera is {camera.width_px} px wide, the depth map {s.width_px}")
    xs = np.ascontiguousarray(xs_m, dtype=np.float64)
    zs = np.ascontiguousarray(zs_m, dtype=np.float64)
    height = np.empty((len(zs), len(xs)), dtype=np.float64)
    source = np.empty((len(zs), len(xs)), dtype=np.int64)
    visible = np.empty((len(zs), len(xs)), dtype=np.bool_)
    a = camera.azimuth_rad
    kernels.sample_grid(s.t_m, s.y_m, s.src, s.counts, xs, zs, float(camera.center_m[0]), float(camera.center_m[2]),
                        np.cos(a), np.sin(a), float(camera.pixel_size_m), int(camera.width_px), float(max_gap_m),
                        float(NEAR_EDGE_REACH_GAPS * max_gap_m), height, source, visible, numba.get_num_threads())
    return BevSample(height, source, visible)


@dataclass
class SightLimits:
    """What the image proves about hidden ground, per grid vertex (R, R), NaN where
    nothing: bound_m, the height of the ray that passed over it (the ground lies
    below, or the ray would have hit it); prior_m, a valley under the bound, whose
    sides fall away from the occluding crest at the terrain's own steep-slope
    statistic (m_back) and run back from the far visible ground at its slope."""

    bound_m: np.ndarray
    prior_m: np.ndarray
    m_back: float


def back_slope(heights_m: np.ndarray, visible: np.ndarray, cell_m: float, camera: OrthoCamera, quantile: float,
               min_cells: int = BACK_SLOPE_MIN_CELLS, min_share: float = BACK_SLOPE_MIN_SHARE,
               hidden_ramp: tuple[float, float] = BACK_SLOPE_HIDDEN_RAMP) -> float:
    """The typical slope of ground that falls away from a crest steeper than the view ray.

    A quantile of the visible ground's slopes facing the camera that are steeper
    than the ray (terrain slopes are assumed to be alike in every direction, and the
    image shows only those facing the camera).

    Parameters
    ----------
    heights_m : (R, R) float64
        Heights in meters, row 0 = south.
    visible : (R, R) bool
        Vertices the image sees; slopes are taken where a vertex and its four
        neighbours are visible.
    cell_m : float
        Vertex spacing, meters.
    camera : OrthoCamera
    quantile : float
        0..1.
    min_cells : int
        Fewer steep cells than this (or than min_share of the inner visible ones)
        give the ray's own slope, tan(e).
    min_share : float
        See min_cells.
    hidden_ramp : (float, float)
        Hidden shares of the grid (not visible): at or below the first the result is
        tan(e), at or above the second the quantile, linear between.

    Returns
    -------
    float
        Rise per meter (unitless).
    """
    tan_e = float(np.tan(camera.elevation_rad))
    gz, gx = np.gradient(heights_m, cell_m)
    rise = gx * np.sin(camera.azimuth_rad) + gz * np.cos(camera.azimuth_rad)
    inner = visible.copy()
    inner[1:] &= visible[:-1]
    inner[:-1] &= visible[1:]
    inner[:, 1:] &= visible[:, :-1]
    inner[:, :-1] &= visible[:, 1:]
    steep = rise[inner & (rise > tan_e)]
    # Without evidence of ground steeper than the ray, hidden pockets are shallow:
    # the ray's own slope (the valley then follows the line of sight).
    if steep.size < max(min_cells, min_share * int(inner.sum())):
        return tan_e
    m = float(np.quantile(steep, quantile))
    lo, hi = hidden_ramp
    w = float(np.clip((1.0 - float(visible.mean()) - lo) / max(hi - lo, 1e-12), 0.0, 1.0))
    return tan_e + (m - tan_e) * w


def sight_limits(s: SliceSamples, camera: OrthoCamera, valid_px: np.ndarray, xs_m: np.ndarray, zs_m: np.ndarray,
                 visible: np.ndarray, m_back: float) -> SightLimits:
    """Line-of-sight limits of the hidden vertices (visible False) of the grid (zs_m[i], xs_m[j]).

    Parameters
    ----------
    s : SliceSamples
    camera : OrthoCamera
    valid_px : (H, W) bool
        Terrain pixels of the depth map.
    xs_m : (R_x,) array_like of float
        The grid's x, meters.
    zs_m : (R_z,) array_like of float
        The grid's z, meters.
    visible : (R_z, R_x) bool
        The vertices the image sees.
    m_back : float
        back_slope's rise per meter.

    Returns
    -------
    SightLimits
        bound_m and prior_m float64 (R_z, R_x), meters, NaN where nothing is known.
    """
    h, w = valid_px.shape
    last = np.maximum(s.counts - 1, 0)
    top_row = np.where(s.counts > 0, s.src[np.arange(w), last] // w, 0)
    # The ray above a column's farthest sample met no terrain: nothing beyond rises over it.
    open_top = (s.counts > 0) & (top_row > 0) & ~valid_px[np.maximum(top_row - 1, 0), np.arange(w)]
    bound = np.empty(visible.shape)
    prior = np.empty(visible.shape)
    a, e = camera.azimuth_rad, camera.elevation_rad
    kernels.hidden_bounds(s.t_m, s.y_m, s.counts, np.ascontiguousarray(xs_m, dtype=np.float64),
                          np.ascontiguousarray(zs_m, dtype=np.float64), float(camera.center_m[0]), float(camera.center_m[2]),
                          np.cos(a), np.sin(a), float(camera.pixel_size_m), int(camera.width_px), float(np.tan(e)),
                          float(camera.pixel_size_m / np.cos(e)), float(m_back), open_top,
                          np.ascontiguousarray(visible), bound, prior)
    return SightLimits(bound, prior, float(m_back))


def fill_holes(values: np.ndarray, known: np.ndarray, iterations: int = TerrainOptions.fill_relax_iterations,
               biharmonic_side: int = FILL_BIHARMONIC_SIDE, max_direct_unknowns: int = FILL_MAX_DIRECT_UNKNOWNS) -> np.ndarray:
    """Fill unknown cells of a 2-D field smoothly, watertight and without a step.

    Coarse-to-fine: the known cells are averaged down a pyramid; on the first level no
    larger than `biharmonic_side` the unknowns are solved exactly as a thin plate
    (biharmonic, sparse direct solve, at most `max_direct_unknowns` of them: a coarser
    level takes over beyond, so the cost is bounded by the grid and not by the share
    of holes; where holes are that large the line of sight and its valley prior shape
    them anyway), which carries the slopes of the visible ground into the hidden
    ground as the far side of a hill does; each finer level starts its unknowns from
    the upsampled coarser solution and relaxes them (Jacobi on the 4-neighbour
    Laplacian) with the known cells fixed.

    Parameters
    ----------
    values : (H, W) array_like of float
        The field (heights in meters, say); unknown cells are ignored.
    known : (H, W) bool
        The cells to keep; ValueError when there is none.
    iterations : int
        Jacobi sweeps per finer level.
    biharmonic_side : int
        The largest side the direct thin-plate solve runs on, cells.
    max_direct_unknowns : int
        The most unknowns the direct solve takes.

    Returns
    -------
    (H, W) float64
        values' units; known cells unchanged, filled ones clipped to the known values'
        range (a thin plate may overshoot).
    """
    known = np.ascontiguousarray(known, dtype=np.bool_)
    values = np.where(known, values, 0.0).astype(np.float64, copy=False)
    if known.all():
        return values
    if not known.any():
        raise ValueError("no known cell to fill from")
    lo, hi = float(np.min(values, where=known, initial=np.inf)), float(np.max(values, where=known, initial=-np.inf))
    out = _fill_level(values, known, iterations, biharmonic_side, max_direct_unknowns)
    # Known cells are already in [lo, hi]: clipping touches only the filled ones.
    return np.clip(out, lo, hi, out=out)


def _biharmonic(values: np.ndarray, known: np.ndarray) -> np.ndarray:
    """Thin-plate fill: minimize the squared Laplacian (5-point, replicated borders)
    over the unknown cells with the known cells fixed.

    The normal equations' rows for the unknowns, (L^T L)[u, :] = L[N, u]^T L[N, :],
    need only the Laplacian rows N of the cells next to an unknown: assembling those
    (not the whole grid's) keeps the cost with the holes. Integer entries, so the
    matrix is exact in any summation order."""
    import scipy.sparse as sp
    from scipy.sparse.linalg import spsolve

    h, w = values.shape
    n = h * w
    unknown = ~known
    near = unknown.copy()  # the unknowns and their 4-neighbours
    near[1:] |= unknown[:-1]
    near[:-1] |= unknown[1:]
    near[:, 1:] |= unknown[:, :-1]
    near[:, :-1] |= unknown[:, 1:]
    rows_k = np.flatnonzero(near)
    m = len(rows_k)
    r, c = np.divmod(rows_k, w)
    cols = [np.clip(r + di, 0, h - 1) * w + np.clip(c + dj, 0, w - 1) for di, dj in ((-1, 0), (1, 0), (0, -1), (0, 1))]
    lap = sp.csr_matrix((np.ones(4 * m), (np.tile(np.arange(m), 4), np.concatenate(cols))), shape=(m, n)) \
        - 4 * sp.csr_matrix((np.ones(m), (np.arange(m), rows_k)), shape=(m, n))
    u = unknown.ravel()
    b_u = (lap[:, u].T @ lap).tocsr()
    x = values.ravel().copy()
    x[u] = spsolve(b_u[:, u].tocsc(), -(b_u[:, ~u] @ x[~u]))
    return x.reshape(h, w)


def _fill_level(values: np.ndarray, known: np.ndarray, iterations: int, biharmonic_side: int, max_direct: int) -> np.ndarray:
    h, w = values.shape
    if known.all():
        return values
    if max(h, w) <= biharmonic_side and int((~known).sum()) <= max_direct and min(h, w) >= 3:
        return _biharmonic(values, known)
    if min(h, w) <= 2:
        out = values.copy()
        out[~known] = values[known].mean()
        return out
    coarse = np.empty(((h + 1) // 2, (w + 1) // 2))
    coarse_known = np.empty(coarse.shape, dtype=np.bool_)
    kernels.halve_masked(values, known, coarse, coarse_known)
    coarse = _fill_level(coarse, coarse_known, iterations, biharmonic_side, max_direct)
    out = values.copy()
    unknown = np.flatnonzero(~known)
    flat = out.reshape(-1)
    kernels.upsample_unknowns(coarse, unknown, h, w, flat)
    kernels.relax_unknowns(flat, unknown, h, w, iterations, np.empty(len(unknown)))
    return out


def bounded_fill(filled_m: np.ndarray, visible: np.ndarray, limits: SightLimits, opts) -> np.ndarray:
    """Hidden vertices under their line of sight; visible vertices stay as measured.

    "bound": the smooth fill cut at the bound; "valley": the fill lowered toward the
    valley prior (its deficit below the fill blurred over `hidden_blend_cells` and
    eased in over `hidden_seam_cells` from the visible ground, where it is zero) and
    cut at the bound again.

    Parameters
    ----------
    filled_m : (R, R) float64
        fill_holes' heights, meters.
    visible : (R, R) bool
        Vertices the image sees.
    limits : SightLimits
        sight_limits' bound and prior, meters.
    opts : TerrainOptions
        hidden_prior ("bound" or "valley"), hidden_blend_cells (sigma, cells) and
        hidden_seam_cells (cells).

    Returns
    -------
    (R, R) float64
        Heights in meters.
    """
    has = np.isfinite(limits.bound_m)
    out = filled_m.copy()
    if opts.hidden_prior == "bound":
        out[has] = np.minimum(out[has], limits.bound_m[has])
        return out
    # How far the valley lies below the smooth fill, blurred across image columns
    # (each column's crest is its own) and eased in from the visible ground: cut off
    # there, the blurred deficit would stand as a step along the seam.
    deficit = np.zeros_like(out)
    deficit[has] = np.maximum(out[has] - limits.prior_m[has], 0.0)
    deficit = cv2.GaussianBlur(deficit, (0, 0), opts.hidden_blend_cells, borderType=cv2.BORDER_REPLICATE)
    if opts.hidden_seam_cells > 0:
        seam = cv2.distanceTransform((~visible).astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
        x = np.clip(seam / opts.hidden_seam_cells, 0.0, 1.0)
        deficit *= x * x * (3.0 - 2.0 * x)
    deficit[visible] = 0.0
    out -= deficit
    out[has] = np.minimum(out[has], limits.bound_m[has])
    return out
