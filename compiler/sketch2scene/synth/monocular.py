"""Depth as a monocular depth model gives it, from the true metric depth.

Kinds (what the stored value p means; d is the true depth along the view in metres):

- "metric": p = d.
- "affine": d = a * p + b, a > 0 (depth up to scale and shift).
- "disparity": d = A / (p - t) + B, A > 0, d - B > 0 everywhere (inverse depth up to
  scale and shift, as Depth-Anything predicts; B lies below the nearest depth by
  0.5-3 times the depth range, so p is not exactly inverse metric depth either).
- "noisy_affine": affine, after three model errors on d: smoothing across occlusion
  edges (near and far depth mixed over a few pixels), a low-frequency warp (a
  smooth additive and depth-proportional error of ~1-3% of the depth range) and
  per-pixel noise.
- "noisy_disparity": disparity, after the same three errors made on the disparity
  itself (fractions of its range), as a network that predicts disparity makes
  them: the far ground, where depth changes fastest with disparity, takes the
  largest errors in meters.

The truth parameters are random per seed and come back with the depth.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

KINDS = ("metric", "affine", "disparity", "noisy_affine", "noisy_disparity")


@dataclass
class MonocularOptions:
    """Strengths of the noisy kinds' errors (fractions are of the range of the value
    they are made on: depth for noisy_affine, disparity for noisy_disparity)."""
    edge_blur_px: float = 2.0  # Gaussian sigma of the mixing across occlusion edges
    edge_jump: float = 4.0  # a depth edge: a neighbour step over this many times the median step
    warp_frac: float = 0.02  # amplitude of the additive low-frequency warp
    warp_scale_frac: float = 0.015  # amplitude of the depth-proportional warp
    warp_wavelength_frac: float = 0.5  # the warp's wavelength, as a share of the image width
    noise_frac: float = 0.002  # per-pixel noise standard deviation
    log_scale_range: tuple[float, float] = (-1.5, 1.5)  # ln a of the affine kinds is drawn in it


def depth_range(depth_m: np.ndarray) -> tuple[float, float]:
    """The nearest and farthest finite depth of a depth image.

    Parameters
    ----------
    depth_m : (H, W) float
        Depth along the view, meters, NaN (or inf) where nothing is seen.

    Returns
    -------
    nearest, farthest : float
        Meters.
    """
    finite = depth_m[np.isfinite(depth_m)]
    return float(finite.min()), float(finite.max())


def occlusion_edges(depth_m: np.ndarray, jump: float) -> np.ndarray:
    """Pixels beside a depth discontinuity: a step to a 4-neighbour over `jump` times the median
    absolute neighbour step, or next to no-hit.

    Parameters
    ----------
    depth_m : (H, W) float
        Depth along the view, meters, NaN where nothing is seen.
    jump : float
        The step, as a multiple of the median absolute neighbour step, that makes an edge.

    Returns
    -------
    (H, W) bool
        True on both sides of each edge, only at finite depths.
    """
    d = np.where(np.isfinite(depth_m), depth_m, np.nan)
    dy = np.abs(np.diff(d, axis=0))
    dx = np.abs(np.diff(d, axis=1))
    steps = np.concatenate([dy[np.isfinite(dy)], dx[np.isfinite(dx)]])
    limit = jump * max(float(np.median(steps)) if steps.size else 0.0, 1e-9)
    big_y = ~(dy <= limit)  # NaN (a no-hit neighbour) counts as an edge
    big_x = ~(dx <= limit)
    edge = np.zeros(d.shape, bool)
    edge[1:] |= big_y
    edge[:-1] |= big_y
    edge[:, 1:] |= big_x
    edge[:, :-1] |= big_x
    return edge & np.isfinite(d)


def _smooth_field(shape: tuple[int, int], wavelength_px: float, rng: np.random.Generator) -> np.ndarray:
    """A smooth random field (H, W) with max |value| = 1."""
    h, w = shape
    step = max(wavelength_px / 2.0, 2.0)
    coarse = rng.standard_normal((int(np.ceil(h / step)) + 4, int(np.ceil(w / step)) + 4))
    rows, cols = np.meshgrid(np.arange(h) / step + 1.5, np.arange(w) / step + 1.5, indexing="ij")
    field = ndimage.map_coordinates(coarse, [rows, cols], order=3, mode="nearest")
    return field / max(float(np.abs(field).max()), 1e-12)


def model_errors(depth_m: np.ndarray, opts: MonocularOptions, rng: np.random.Generator) -> np.ndarray:
    """The noisy kinds' errors applied to a depth image: mixing across occlusion edges, a
    low-frequency warp and per-pixel noise.

    Parameters
    ----------
    depth_m : (H, W) float
        True depth along the view, meters (or disparity, in its own units), NaN
        where nothing is seen.
    opts : MonocularOptions
        The errors' strengths (fractions of depth_m's range).
    rng : numpy.random.Generator
        Draws the warp's two fields and the noise, in that order.

    Returns
    -------
    (H, W) float64
        depth_m with the errors, in its units, NaN where it is.
    """
    valid = np.isfinite(depth_m)
    lo, hi = depth_range(depth_m)
    span = hi - lo
    d = np.where(valid, depth_m, 0.0)
    out = d.copy()
    if opts.edge_blur_px > 0:
        # Normalised convolution over valid pixels: near and far depth mix across
        # the edge; the blend weight is itself smooth, so the band has no seam.
        wsum = ndimage.gaussian_filter(valid.astype(np.float64), opts.edge_blur_px)
        blurred = ndimage.gaussian_filter(d, opts.edge_blur_px) / np.maximum(wsum, 1e-12)
        band = ndimage.binary_dilation(occlusion_edges(depth_m, opts.edge_jump), iterations=int(np.ceil(opts.edge_blur_px)))
        weight = np.clip(ndimage.gaussian_filter(band.astype(np.float64), opts.edge_blur_px) * 2.0, 0.0, 1.0)
        out = d + weight * (blurred - d)
    wavelength = opts.warp_wavelength_frac * depth_m.shape[1]
    add = _smooth_field(depth_m.shape, wavelength, rng)
    mul = _smooth_field(depth_m.shape, wavelength, rng)
    out = out + span * opts.warp_frac * add + opts.warp_scale_frac * mul * (out - lo)
    out = out + span * opts.noise_frac * rng.standard_normal(depth_m.shape)
    return np.where(valid, out, np.nan)


def to_monocular(depth_m: np.ndarray, kind: str, opts: MonocularOptions, seed: int) -> tuple[np.ndarray, dict]:
    """The depth a monocular model of a kind stores, and that kind's truth parameters.

    Parameters
    ----------
    depth_m : (H, W) float
        True metric depth along the view, meters, NaN where nothing is seen.
    kind : str
        One of KINDS (ValueError otherwise).
    opts : MonocularOptions
        The noisy kinds' error strengths.
    seed : int
        Draws the parameters (and the noisy kinds' errors).

    Returns
    -------
    stored : (H, W) float64
        p per the module's kinds (metric: meters; the others in arbitrary units), NaN
        where depth_m is.
    truth : dict
        JSON-ready: {"kind"} and the kind's parameters ("a", "b" for the affine
        kinds, meters per unit and meters; "A", "t", "B" for the disparity kinds;
        the noisy kinds' error strengths and depth_range_m, and noisy_disparity's
        disparity_range).
    """
    if kind not in KINDS:
        raise ValueError(f"depth kind must be one of {KINDS}, got {kind!r}")
    rng = np.random.default_rng([seed, 4242])
    lo, hi = depth_range(depth_m)
    span = max(hi - lo, 1e-9)
    if kind == "metric":
        return depth_m.copy(), {"kind": "metric"}
    if kind in ("disparity", "noisy_disparity"):
        offset = lo - rng.uniform(0.5, 3.0) * span  # B
        inv_span = 1.0 / (lo - offset) - 1.0 / (hi - offset)
        scale = rng.uniform(0.5, 20.0) / inv_span  # A: the stored range is 0.5-20 units
        shift = rng.uniform(-1.0, 1.0) * scale / (hi - offset)  # t
        stored = scale / (depth_m - offset) + shift
        truth = {"kind": kind, "A": float(scale), "t": float(shift), "B": float(offset)}
        if kind == "noisy_disparity":
            truth.update(_error_strengths(opts), depth_range_m=span, disparity_range=float(np.ptp(stored[np.isfinite(stored)])))
            stored = model_errors(stored, opts, rng)
        return stored, truth
    a = float(np.exp(rng.uniform(*opts.log_scale_range)))
    b = float(rng.uniform(-1.0, 1.0) * span)
    truth: dict = {"kind": kind, "a": a, "b": b}
    d = depth_m
    if kind == "noisy_affine":
        d = model_errors(depth_m, opts, rng)
        truth.update(_error_strengths(opts), depth_range_m=span)
    return (d - b) / a, truth


def _error_strengths(opts: MonocularOptions) -> dict:
    """The noisy kinds' error strengths, as truth.json records them."""
    return dict(edge_blur_px=opts.edge_blur_px, edge_jump=opts.edge_jump, warp_frac=opts.warp_frac,
                warp_scale_frac=opts.warp_scale_frac, warp_wavelength_frac=opts.warp_wavelength_frac, noise_frac=opts.noise_frac)


def to_metric(stored: np.ndarray, truth: dict) -> np.ndarray:
    """Invert to_monocular's transform with its truth parameters (the noisy kinds' errors stay in).

    Parameters
    ----------
    stored : (H, W) array_like of float
        The stored depth p.
    truth : dict
        to_monocular's truth parameters.

    Returns
    -------
    (H, W) float64
        Depth along the view, meters.
    """
    kind = truth["kind"]
    if kind == "metric":
        return np.asarray(stored, np.float64).copy()
    if kind in ("disparity", "noisy_disparity"):
        return truth["A"] / (np.asarray(stored, np.float64) - truth["t"]) + truth["B"]
    return truth["a"] * np.asarray(stored, np.float64) + truth["b"]
