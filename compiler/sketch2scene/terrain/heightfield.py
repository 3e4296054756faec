"""Isometric depth -> bird's-eye heightfield, without Poisson reconstruction.

An orthographic camera sees each image column as one vertical slice of the world
(geometry.camera). In a slice the visible terrain is a polyline y(t) over the
distance t along the viewing direction, ordered by image row. So a bird's-eye grid
point (x, z) is answered exactly by 1-D interpolation in the two image columns that
bracket it: no meshing, no pinholes, O(N log N) and fully vectorized.

Where consecutive samples of a slice are far apart in t, the ground between them was
hidden (the far side of a hill): those grid points are left unknown and then filled
by a harmonic membrane solved coarse-to-fine, which is smooth, watertight and meets
the visible terrain without a step.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from ..geometry.camera import OrthoCamera


@dataclass
class SliceSamples:
    """Visible terrain samples sorted by (image column, t).

    key: float64 (N,) = column * span + (t - t_min); y_m: float64 (N,) heights;
    src: int64 (N,) flat pixel index (row * W + col) of each sample."""

    key: np.ndarray
    y_m: np.ndarray
    src: np.ndarray
    t_min: float
    span: float
    width_px: int


@dataclass
class BevSample:
    """Bird's-eye samples at query points: height (NaN where hidden), the flat pixel
    index of the nearest visible source sample (-1 where none) and its distance."""

    height_m: np.ndarray
    source_px: np.ndarray


def build_slices(camera: OrthoCamera, depth_m: np.ndarray, valid: np.ndarray) -> SliceSamples:
    """World slice samples of every valid pixel of a metric depth map (H, W)."""
    h, w = depth_m.shape
    rows, cols = np.nonzero(valid)
    d = depth_m[rows, cols]
    x_off, y_off = camera.image_offsets_m(cols, rows)
    e = camera.elevation_rad
    t = y_off * np.sin(e) + d * np.cos(e)
    y = camera.center_m[1] + y_off * np.cos(e) - d * np.sin(e)
    t_min = float(t.min())
    span = float(t.max() - t_min) * 2.0 + 1.0
    key = cols.astype(np.float64) * span + (t - t_min)
    order = np.argsort(key, kind="stable")
    return SliceSamples(key[order], y[order], (rows * w + cols)[order].astype(np.int64), t_min, span, w)


def _sample_column(s: SliceSamples, col: np.ndarray, t: np.ndarray, max_gap_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Heights at (integer column, t): NaN outside the column's samples or across a
    gap; and the nearest source pixel in that column (-1 where the column is empty)."""
    n = len(s.key)
    col_start = col.astype(np.float64) * s.span
    q = col_start + (t - s.t_min)
    hi = np.searchsorted(s.key, q, side="left")
    lo_c = np.maximum(hi - 1, 0)
    hi_c = np.minimum(hi, n - 1)
    k_lo, k_hi = s.key[lo_c], s.key[hi_c]
    inside_cols = (col >= 0) & (col < s.width_px)
    # Same column iff the key lies in [col * span, (col + 1) * span).
    lo_ok = inside_cols & (hi > 0) & (k_lo >= col_start)
    hi_ok = inside_cols & (hi < n) & (k_hi < col_start + s.span)
    gap = k_hi - k_lo
    ok = lo_ok & hi_ok & (gap <= max_gap_m)
    frac = np.where(ok, (q - k_lo) / np.where(gap > 0, gap, 1.0), 0.0)
    height = np.where(ok, s.y_m[lo_c] + (s.y_m[hi_c] - s.y_m[lo_c]) * frac, np.nan)
    use_hi = hi_ok & (~lo_ok | (k_hi - q < q - k_lo))
    src = np.where(use_hi, s.src[hi_c], np.where(lo_ok, s.src[lo_c], -1))
    return height, src


def sample_bev(s: SliceSamples, camera: OrthoCamera, x_m: np.ndarray, z_m: np.ndarray, max_gap_m: float,
               chunk: int = 1 << 21) -> BevSample:
    """Sample the visible terrain at ground positions (any shape), in chunks of
    `chunk` points to bound the temporaries."""
    x_flat, z_flat = np.asarray(x_m).reshape(-1), np.asarray(z_m).reshape(-1)
    height = np.empty(x_flat.shape, dtype=np.float64)
    source = np.empty(x_flat.shape, dtype=np.int64)
    for lo in range(0, len(x_flat), chunk):
        sl = slice(lo, lo + chunk)
        col_f, t = camera.slice_coords(x_flat[sl], z_flat[sl])
        c0 = np.floor(col_f).astype(np.int64)
        w1 = col_f - c0
        h0, src0 = _sample_column(s, c0, t, max_gap_m)
        h1, src1 = _sample_column(s, c0 + 1, t, max_gap_m)
        f0, f1 = np.isfinite(h0), np.isfinite(h1)
        height[sl] = np.where(f0 & f1, h0 + (h1 - h0) * w1, np.where(f0, h0, h1))
        # Nearest source: the nearer column when it has one.
        source[sl] = np.where(((w1 < 0.5) & (src0 >= 0)) | (src1 < 0), src0, src1)
    shape = np.shape(x_m)
    return BevSample(height.reshape(shape), source.reshape(shape))


def fill_holes(values: np.ndarray, known: np.ndarray, iterations: int = 40, biharmonic_side: int = 513,
               max_direct_unknowns: int = 200_000) -> np.ndarray:
    """Fill unknown cells of a 2-D field smoothly, watertight and without a step.

    Coarse-to-fine: the known cells are averaged down a pyramid; on the first level
    no larger than `biharmonic_side` the unknowns are solved exactly as a thin plate
    (biharmonic, sparse direct solve), which carries the slopes of the visible ground
    into the hidden ground as the far side of a hill does; each finer level starts its
    unknowns from the upsampled coarser solution and relaxes them (Jacobi on the
    4-neighbour Laplacian) with the known cells fixed. The result is clipped to the
    range of the known values (a thin plate may overshoot)."""
    values = np.where(known, values, 0.0).astype(np.float64)
    if known.all():
        return values
    if not known.any():
        raise ValueError("no known cell to fill from")
    lo, hi = float(values[known].min()), float(values[known].max())
    out = _fill_level(values, known.astype(bool), iterations, biharmonic_side, max_direct_unknowns)
    return np.where(known, values, np.clip(out, lo, hi))


def _biharmonic(values: np.ndarray, known: np.ndarray) -> np.ndarray:
    """Thin-plate fill: minimize the squared Laplacian (5-point, replicated borders)
    over the unknown cells with the known cells fixed."""
    import scipy.sparse as sp
    from scipy.sparse.linalg import spsolve

    h, w = values.shape
    n = h * w
    idx = np.arange(n).reshape(h, w)
    rows, cols = [], []
    for di, dj in ((-1, 0), (1, 0), (0, -1), (0, 1)):
        ii = np.clip(np.arange(h)[:, None] + di, 0, h - 1)
        jj = np.clip(np.arange(w)[None, :] + dj, 0, w - 1)
        rows.append(idx.ravel())
        cols.append(np.broadcast_to(idx[ii, jj], (h, w)).ravel())
    lap = sp.csr_matrix((np.ones(4 * n), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)) - 4 * sp.identity(n, format="csr")
    b = (lap.T @ lap).tocsr()
    u = ~known.ravel()
    x = values.ravel().copy()
    b_u = b[u]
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
    # Masked 2x2 average down to the coarser level (pad to even size by edge copy).
    ph, pw = h + (h % 2), w + (w % 2)
    v = np.pad(values * known, ((0, ph - h), (0, pw - w)), mode="edge")
    k = np.pad(known.astype(np.float64), ((0, ph - h), (0, pw - w)), mode="edge")
    vs = v.reshape(ph // 2, 2, pw // 2, 2).sum(axis=(1, 3))
    ks = k.reshape(ph // 2, 2, pw // 2, 2).sum(axis=(1, 3))
    coarse_known = ks > 0
    coarse = _fill_level(np.where(coarse_known, vs / np.maximum(ks, 1e-12), 0.0), coarse_known, iterations, biharmonic_side, max_direct)
    up = ndimage.zoom(coarse, (ph / coarse.shape[0], pw / coarse.shape[1]), order=1, mode="nearest", grid_mode=True)[:h, :w]
    out = np.where(known, values, up)
    unknown = np.flatnonzero(~known)
    rows, cols = np.divmod(unknown, w)
    nbrs = [np.clip(rows - 1, 0, h - 1) * w + cols, np.clip(rows + 1, 0, h - 1) * w + cols,
            rows * w + np.clip(cols - 1, 0, w - 1), rows * w + np.clip(cols + 1, 0, w - 1)]
    flat = out.reshape(-1)
    for _ in range(iterations):
        flat[unknown] = 0.25 * (flat[nbrs[0]] + flat[nbrs[1]] + flat[nbrs[2]] + flat[nbrs[3]])
    return out
