"""Smoothing whose cost does not grow with the kernel width (meters stay meters at
any heightmap resolution, so kernels in cells grow with it), and distances to a
region, both by OpenCV's SIMD, multithreaded filters."""
from __future__ import annotations

import cv2
import numpy as np

from ..defaults import FILTER_EXACT_BELOW_SIGMA as EXACT_BELOW_SIGMA


def smooth(a: np.ndarray, sigma_cells: float) -> np.ndarray:
    """Gaussian blur of a 2-D array with edge-replicating borders, its cost independent of the kernel's width.

    Small sigmas use an exact Gaussian. Larger ones blur a block-averaged copy (blocks
    of k ~ sigma/2 cells, so the coarse sigma stays >= 2 cells) and interpolate it
    back: the result differs from the exact blur by well under a percent of the
    signal.

    Parameters
    ----------
    a : (H, W) array_like of float
        Any units (heights in meters, weights, ...).
    sigma_cells : float
        The Gaussian's sigma, cells; <= 0 returns a as float32, unblurred.

    Returns
    -------
    (H, W) float32
        a's units.
    """
    a = np.asarray(a, dtype=np.float32)
    if sigma_cells <= 0:
        return a
    k, coarse_sigma = block_plan(sigma_cells)
    if k == 1:
        return gaussian(a, sigma_cells)
    h, w = a.shape
    coarse = _coarse_blur(a, k, coarse_sigma)
    return _bilinear_grid(coarse, _block_coords(np.arange(h), k), _block_coords(np.arange(w), k))


def smooth_at(a: np.ndarray, sigma_cells: float, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """smooth(a, sigma_cells)[rows, cols], the same bytes, without the whole-grid result where the
    blur runs on blocks: for the few cells that need it.

    Parameters
    ----------
    a : (H, W) array_like of float
    sigma_cells : float
        The Gaussian's sigma, cells.
    rows, cols : (N,) int
        The cells wanted.

    Returns
    -------
    (N,) float32
        a's units.
    """
    a = np.asarray(a, dtype=np.float32)
    if sigma_cells <= 0:
        return a[rows, cols]
    k, coarse_sigma = block_plan(sigma_cells)
    if k == 1:
        return gaussian(a, sigma_cells)[rows, cols]
    coarse = _coarse_blur(a, k, coarse_sigma)
    r0, r1, fr = _taps(_block_coords(rows, k), coarse.shape[0])
    c0, c1, fc = _taps(_block_coords(cols, k), coarse.shape[1])
    # The operations of _bilinear_grid, in its order: along columns, then rows.
    top = coarse[r0, c0] * (1 - fc) + coarse[r0, c1] * fc
    bottom = coarse[r1, c0] * (1 - fc) + coarse[r1, c1] * fc
    out = top * (1 - fr)
    out += bottom * fr
    return out


def _coarse_blur(a: np.ndarray, k: int, coarse_sigma: float) -> np.ndarray:
    """Means of k x k blocks (the grid padded by repeating its edges), blurred."""
    h, w = a.shape
    ph, pw = -(-h // k) * k, -(-w // k) * k
    padded = np.pad(a, ((0, ph - h), (0, pw - w)), mode="edge")
    return gaussian(padded.reshape(ph // k, k, pw // k, k).mean(axis=(1, 3)), coarse_sigma)


def _block_coords(i: np.ndarray, k: int) -> np.ndarray:
    """Fine cell indices -> coordinates on the block grid (float32): block centers
    sit at (j + 0.5) k - 0.5 in fine coordinates."""
    return (np.asarray(i).astype(np.float32) + 0.5) / k - 0.5


def gaussian(a: np.ndarray, sigma_cells: float) -> np.ndarray:
    """Exact Gaussian blur with replicated edges, truncated at 4 sigma like
    scipy.ndimage.gaussian_filter, whose result it matches to float32 rounding.

    Parameters
    ----------
    a : (H, W) array_like of float
    sigma_cells : float
        The Gaussian's sigma, cells; <= 0 returns a float32 copy.

    Returns
    -------
    (H, W) float32
        a's units.
    """
    a = np.ascontiguousarray(a, dtype=np.float32)
    if sigma_cells <= 0:
        return a.copy()
    size = 2 * int(4.0 * sigma_cells + 0.5) + 1
    return cv2.GaussianBlur(a, (size, size), sigma_cells, sigmaY=sigma_cells, borderType=cv2.BORDER_REPLICATE)


def distance_cells(inside: np.ndarray) -> np.ndarray:
    """Exact Euclidean distance from each True cell to the nearest False cell, as
    scipy.ndimage.distance_transform_edt.

    Parameters
    ----------
    inside : (H, W) array_like of bool

    Returns
    -------
    (H, W) float32
        Cells; 0 on False cells, inf everywhere if there is none.
    """
    inside = np.asarray(inside, dtype=bool)
    if inside.all():
        return np.full(inside.shape, np.inf, dtype=np.float32)
    return cv2.distanceTransform(inside.astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)


def block_plan(sigma_cells: float, coarse_sigma_min: float = EXACT_BELOW_SIGMA / 2) -> tuple[int, float]:
    """(block size k in cells, Gaussian sigma in blocks) for a blur of sigma_cells:
    blocks of k ~ sigma / coarse_sigma_min cells, k = 1 (an exact blur) where that
    is under 2 (by default below EXACT_BELOW_SIGMA)."""
    k = int(sigma_cells // coarse_sigma_min)
    if k < 2:
        return 1, float(sigma_cells)
    # Block averaging and bilinear interpolation add variance (~k^2/12 and ~k^2/6
    # per axis): take it off the coarse blur.
    return k, float(np.sqrt(max(sigma_cells**2 - k * k / 4.0, (sigma_cells / 2) ** 2)) / k)


def _bilinear_grid(coarse: np.ndarray, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """coarse sampled at the outer product of fractional rows x cols (clamped),
    separably: along columns on the few coarse rows, then whole-row blends."""

    c0, c1, fc = _taps(cols, coarse.shape[1])
    r0, r1, fr = _taps(rows, coarse.shape[0])
    across = coarse[:, c0] * (1 - fc) + coarse[:, c1] * fc  # (coarse rows, W)
    out = across[r0]
    out *= (1 - fr)[:, None]
    out += across[r1] * fr[:, None]
    return out.astype(np.float32, copy=False)


def _taps(x: np.ndarray, n: int):
    """Linear-interpolation taps (i0, i1, fraction) at coordinates x of n samples, clamped."""
    x = np.clip(x, 0, n - 1)
    i0 = np.minimum(x.astype(np.int64), max(n - 2, 0))
    i1 = np.minimum(i0 + 1, n - 1)
    return i0, i1, (x - i0).astype(np.float32)
