"""Smoothing whose cost does not grow with the kernel width (meters stay meters at
any heightmap resolution, so kernels in cells grow with it), and distances to a
region, both by OpenCV's SIMD, multithreaded filters."""
from __future__ import annotations

import cv2
import numpy as np

from ..defaults import DENOISE_RADIUS_PX, DENOISE_RANGE_SIGMAS, DENOISE_SPACE_SIGMA_PX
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


def depth_noise_m(depth_m: np.ndarray) -> float:
    """The per-pixel noise of a depth map: the robust spread (1.4826 MAD) of its third
    differences along image rows and along columns, over sqrt(20) (white noise of sigma s
    gives third differences of variance 20 s^2), the smaller of the two directions. Smooth
    ground and occlusion edges hardly move the median; second differences would still
    read the curvature of ground seen through coarse pixels as noise.

    Parameters
    ----------
    depth_m : (H, W) array_like of float
        Depth, meters, NaN where there is none.

    Returns
    -------
    float
        The noise's standard deviation, meters; 0.0 with fewer than 4 valid pixels in a line.
    """
    depth = np.asarray(depth_m, dtype=np.float64)
    spreads = []
    for axis in (0, 1):
        dd = np.diff(depth, 3, axis=axis)
        v = dd[np.isfinite(dd)]
        if v.size:
            spreads.append(1.4826 * float(np.median(np.abs(v - np.median(v)))) / np.sqrt(20.0))
    return min(spreads) if spreads else 0.0


def denoise_depth(depth_m: np.ndarray, noise_m: float, radius_px: int = DENOISE_RADIUS_PX,
                  space_sigma_px: float = DENOISE_SPACE_SIGMA_PX, range_sigmas: float = DENOISE_RANGE_SIGMAS
                  ) -> np.ndarray:
    """Edge-preserving smoothing of a noisy depth map: OpenCV's bilateral filter (a disc
    of `radius_px`) whose range sigma is `range_sigmas` times the measured noise, so
    depth steps of many noise sigmas (occlusion edges, scarps) keep their sides apart.
    Pixels without depth take a depth far beyond every other (no weight to give) and
    stay without.

    Parameters
    ----------
    depth_m : (H, W) array_like of float
        Depth, meters, NaN where there is none.
    noise_m : float
        depth_noise_m's estimate, meters (> 0).
    radius_px : int
        The window's radius, pixels.
    space_sigma_px : float
        The spatial Gaussian's sigma, pixels.
    range_sigmas : float
        The range Gaussian's sigma in units of noise_m.

    Returns
    -------
    (H, W) float64
        Meters (float32 precision), NaN where depth_m is.
    """
    depth = np.asarray(depth_m, dtype=np.float64)
    ok = np.isfinite(depth)
    if not ok.any():
        return depth.copy()
    range_sigma_m = range_sigmas * noise_m
    # 20 range sigmas away: a weight of exp(-200), nothing.
    far = float(depth[ok].max()) + 20.0 * range_sigma_m
    src = np.where(ok, depth, far).astype(np.float32)
    out = cv2.bilateralFilter(src, 2 * int(radius_px) + 1, range_sigma_m, space_sigma_px, borderType=cv2.BORDER_REPLICATE)
    return np.where(ok, out.astype(np.float64), np.nan)
