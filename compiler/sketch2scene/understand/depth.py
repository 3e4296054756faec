"""Monocular disparity -> the affine depth the compiler calibrates.

Depth-Anything V2 (like MiDaS and DPT before it) predicts *relative inverse depth*:
a disparity map, larger = nearer, defined only up to an unknown scale s and shift t
(it is trained with an affine-invariant loss on inverse depth). Model it as

    p = s / (D + d) + t,

d the depth along the view, D the distance the model implicitly assumes. Then
1 / (p - t) = (D + d) / s is *exactly* affine in d: once t is known, the compiler's
calibration (scale from a level water surface or level-ground row steps, shift from
the scene's center convention; docs/terrain.md) recovers metric depth.

t is found from the geometry: a water surface is level, and the depth of a level
surface seen by the orthographic camera is affine in the image row offset Y, so t
is the shift that makes 1 / (p - t) most nearly affine in Y over the water pixels
(a one-dimensional search; t -> -infinity is the first-order conversion -p). With
too little water the first-order conversion is used: 1/(D + d) = 1/D - d/D^2 + ...,
good when the scene's depth range is small against D. The errors of both are
measured in tests/understand/test_depth.py.
"""
from __future__ import annotations

import numpy as np

MIN_WATER_PIXELS = 400


def _affine_residual(z: np.ndarray, y: np.ndarray) -> float:
    """Median absolute residual of a robust line z ~ a y + b (refit on inliers: shore
    pixels mislabelled as water must not steer it), relative to z's spread."""
    keep = np.ones(len(z), bool)
    for _ in range(3):
        a, b = np.polyfit(y[keep], z[keep], 1)
        resid = np.abs(z - (a * y + b))
        keep = resid <= max(3.0 * float(np.median(resid[keep])), 1e-300)
    return float(np.median(resid) / (np.median(np.abs(z - np.median(z))) + 1e-300))


def estimate_shift(disparity: np.ndarray, valid: np.ndarray, water: np.ndarray, y_offset: np.ndarray) -> float | None:
    """The disparity shift t that makes 1/(p - t) affine in Y on the water; None
    when there is too little water or the first-order conversion fits as well."""
    w = water & valid & np.isfinite(disparity)
    if w.sum() < MIN_WATER_PIXELS:
        return None
    p_valid = disparity[valid & np.isfinite(disparity)]
    p_min, spread = float(p_valid.min()), float(np.ptp(p_valid)) or 1.0
    p, y = disparity[w].astype(np.float64), y_offset[w].astype(np.float64)
    first_order = _affine_residual(-p, y)
    # t = p_min - exp(u) * spread: keeps p - t > 0 on every valid pixel.
    us = np.linspace(-7.0, 9.0, 161)
    res = [_affine_residual(1.0 / (p - (p_min - np.exp(u) * spread)), y) for u in us]
    k = int(np.argmin(res))
    lo, hi = us[max(k - 1, 0)], us[min(k + 1, len(us) - 1)]
    for _ in range(40):  # golden-section refinement
        m1, m2 = lo + 0.382 * (hi - lo), lo + 0.618 * (hi - lo)
        r1 = _affine_residual(1.0 / (p - (p_min - np.exp(m1) * spread)), y)
        r2 = _affine_residual(1.0 / (p - (p_min - np.exp(m2) * spread)), y)
        lo, hi = (lo, m2) if r1 < r2 else (m1, hi)
    u = 0.5 * (lo + hi)
    best = _affine_residual(1.0 / (p - (p_min - np.exp(u) * spread)), y)
    # Only a clear win: a noisy model must not trade a safe first order for a spurious t.
    return p_min - float(np.exp(u)) * spread if best < 0.5 * first_order else None


def disparity_to_affine_depth(disparity: np.ndarray, valid: np.ndarray, shift: float | None = None) -> np.ndarray:
    """float32 (H, W) affine depth (grows away from the camera, unit robust spread,
    median 0 over valid pixels); NaN where not valid. shift: the disparity shift t
    (estimate_shift), None for the first-order conversion."""
    d = np.asarray(disparity, dtype=np.float64)
    v = valid & np.isfinite(d)
    out = np.full(d.shape, np.nan, np.float32)
    if not v.any():
        return out
    z = 1.0 / (d[v] - shift) if shift is not None else -d[v]
    med = float(np.median(z))
    spread = float(np.median(np.abs(z - med))) or float(np.ptp(z)) or 1.0
    out[v] = ((z - med) / spread).astype(np.float32)
    return out
