"""Test oracle: the earlier all-numpy slice rasterizer (global sort + searchsorted),
kept so the compiled kernels of terrain.kernels are checked against an independent
implementation of the same interpolation rule."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sketch2scene.geometry.camera import OrthoCamera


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
    # In front of the column's nearest sample, within half the gap limit: its height.
    front = hi_ok & ~lo_ok & (k_hi - q <= 0.5 * max_gap_m)
    height = np.where(front, s.y_m[hi_c], height)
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
