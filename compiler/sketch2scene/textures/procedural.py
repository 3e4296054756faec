"""The default texture library, generated procedurally: seamless, tileable, distinct
per category, with matching normal maps.

Tileability comes from construction: every noise field is synthesized in the Fourier
domain on a periodic grid, so the left edge continues the right one exactly.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..defaults import (TEXTURE_MIX_NOISE, TEXTURE_MIX_PATTERN, TEXTURE_NORMAL_SLOPE_DIV, TEXTURE_PATTERN_SHADE,
                        TEXTURE_TILE_PX)


@dataclass(frozen=True)
class TileStyle:
    """How one default tile looks: two sRGB colors mixed by fractal noise, plus grain."""

    category: str
    variant: str
    color_a: tuple[float, float, float]
    color_b: tuple[float, float, float]
    beta: float  # spectral slope of the mixing noise; larger = smoother blotches
    grain: float  # amplitude of fine per-texel noise
    bump: float  # normal map strength
    tile_size_m: float
    smoothness: float
    pattern: str = "noise"  # "noise", "cracks", "gravel", "ripples"


# Several variants per category, so color matching has a real choice.
DEFAULT_STYLES: tuple[TileStyle, ...] = (
    TileStyle("grass", "lush", (0.20, 0.42, 0.12), (0.35, 0.55, 0.18), 2.0, 0.10, 1.0, 6.0, 0.10),
    TileStyle("grass", "dry", (0.45, 0.48, 0.22), (0.58, 0.55, 0.30), 2.0, 0.10, 1.0, 6.0, 0.10),
    TileStyle("grass", "dark", (0.12, 0.28, 0.10), (0.22, 0.38, 0.14), 2.0, 0.10, 1.0, 6.0, 0.10),
    TileStyle("rock", "gray", (0.38, 0.37, 0.36), (0.55, 0.54, 0.52), 1.6, 0.08, 2.5, 8.0, 0.25, "cracks"),
    TileStyle("rock", "brown", (0.36, 0.29, 0.22), (0.52, 0.44, 0.35), 1.6, 0.08, 2.5, 8.0, 0.25, "cracks"),
    TileStyle("sand", "beach", (0.80, 0.72, 0.52), (0.88, 0.82, 0.64), 2.4, 0.06, 0.6, 5.0, 0.15, "ripples"),
    TileStyle("sand", "desert", (0.76, 0.56, 0.34), (0.85, 0.66, 0.42), 2.4, 0.06, 0.6, 5.0, 0.15, "ripples"),
    TileStyle("snow", "fresh", (0.88, 0.90, 0.94), (0.97, 0.98, 1.00), 2.6, 0.03, 0.4, 8.0, 0.45),
    TileStyle("snow", "icy", (0.74, 0.82, 0.90), (0.88, 0.93, 0.98), 2.2, 0.04, 0.6, 8.0, 0.60),
    TileStyle("road", "dirt", (0.45, 0.36, 0.26), (0.56, 0.46, 0.34), 2.0, 0.12, 1.2, 4.0, 0.10, "gravel"),
    TileStyle("road", "cobble", (0.40, 0.40, 0.40), (0.52, 0.50, 0.48), 1.8, 0.10, 2.0, 3.0, 0.20, "gravel"),
    TileStyle("riverbed", "mud", (0.30, 0.27, 0.20), (0.40, 0.36, 0.27), 2.2, 0.08, 1.0, 5.0, 0.40),
    TileStyle("riverbed", "pebbles", (0.42, 0.40, 0.35), (0.55, 0.52, 0.46), 1.8, 0.10, 1.6, 4.0, 0.35, "gravel"),
    TileStyle("dirt", "earth", (0.38, 0.28, 0.18), (0.48, 0.37, 0.25), 2.0, 0.10, 1.2, 5.0, 0.10),
)


def periodic_noise(size_px: int, beta: float, rng: np.random.Generator) -> np.ndarray:
    """Tileable fractal noise with power spectrum ~ 1/f^beta, synthesized in the Fourier domain.

    Parameters
    ----------
    size_px : int
        S, texels a side.
    beta : float
        The spectral slope; larger gives smoother blotches.
    rng : numpy.random.Generator
        Draws one (S, S) standard normal field.

    Returns
    -------
    (S, S) float64
        Unitless, its 1st and 99th percentiles stretched to 0 and 1, clipped to [0, 1];
        the last row and column continue into the first.
    """
    white = rng.standard_normal((size_px, size_px))
    fy = np.fft.fftfreq(size_px)[:, None]
    fx = np.fft.rfftfreq(size_px)[None, :]
    f = np.sqrt(fx * fx + fy * fy)
    f[0, 0] = 1.0
    spectrum = np.fft.rfft2(white) / f ** (beta / 2.0)
    spectrum[0, 0] = 0.0
    field = np.fft.irfft2(spectrum, s=(size_px, size_px))
    lo, hi = np.percentile(field, [1, 99])
    return np.clip((field - lo) / max(hi - lo, 1e-12), 0.0, 1.0)


def _pattern(style: TileStyle, size_px: int, rng: np.random.Generator) -> np.ndarray:
    """A periodic height pattern in [0, 1] characteristic of the category."""
    if style.pattern == "cracks":
        n = periodic_noise(size_px, 1.4, rng)
        cracks = 1.0 - np.clip(np.abs(n - 0.5) * 12.0, 0.0, 1.0)  # thin valleys along one level set
        return np.clip(periodic_noise(size_px, 1.8, rng) - 0.6 * cracks, 0.0, 1.0)
    if style.pattern == "gravel":
        cells = periodic_noise(size_px, 3.2, rng)
        return np.clip(0.5 * cells + 0.5 * (periodic_noise(size_px, 0.8, rng) > 0.55), 0.0, 1.0)
    if style.pattern == "ripples":
        y = np.arange(size_px)[:, None] / size_px
        warp = periodic_noise(size_px, 3.0, rng)
        waves = 0.5 + 0.5 * np.sin(2 * np.pi * (8 * y + 1.5 * warp))  # 8 whole periods: tileable
        return np.clip(0.6 * waves + 0.4 * periodic_noise(size_px, 2.0, rng), 0.0, 1.0)
    return periodic_noise(size_px, style.beta, rng)


def normal_map(height: np.ndarray, strength: float) -> np.ndarray:
    """Tangent-space normal map of a periodic height pattern (OpenGL/Unity convention, +Y up in the
    image), central differences with wraparound.

    Parameters
    ----------
    height : (H, W) float
        The pattern in 0..1, row 0 = top of the image.
    strength : float
        Slope scale: the surface's slope is strength times the height's change per
        1/TEXTURE_NORMAL_SLOPE_DIV (64) of the image's width (or height), whatever its
        size in texels.

    Returns
    -------
    (H, W, 3) uint8
        Unit normals (x right, y up in the image, z out) mapped from -1..1 to 0..255;
        linear data, not sRGB.
    """
    dx = (np.roll(height, -1, axis=1) - np.roll(height, 1, axis=1)) * 0.5 * strength * height.shape[1] / TEXTURE_NORMAL_SLOPE_DIV
    dy = (np.roll(height, 1, axis=0) - np.roll(height, -1, axis=0)) * 0.5 * strength * height.shape[0] / TEXTURE_NORMAL_SLOPE_DIV
    n = np.stack([-dx, -dy, np.ones_like(height)], axis=-1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    return np.rint((n * 0.5 + 0.5) * 255.0).astype(np.uint8)


def generate_tile(style: TileStyle, size_px: int = TEXTURE_TILE_PX, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """A seamless albedo and its normal map for a style, deterministic in `seed`.

    Parameters
    ----------
    style : TileStyle
        Colors (sRGB 0..1), noise slope, grain, bump and pattern.
    size_px : int
        S, texels a side.
    seed : int
        With the style's category and variant, seeds every draw.

    Returns
    -------
    albedo : (S, S, 3) uint8
        sRGB.
    normal : (S, S, 3) uint8
        normal_map of the tile's height pattern.
    """
    key = sum(map(ord, f"{style.category}/{style.variant}"))
    rng = np.random.default_rng([seed, key])
    mix = periodic_noise(size_px, style.beta, rng)
    height = _pattern(style, size_px, rng)
    grain = rng.standard_normal((size_px, size_px)) * style.grain
    a, b = np.array(style.color_a), np.array(style.color_b)
    t = np.clip(TEXTURE_MIX_NOISE * mix + TEXTURE_MIX_PATTERN * height, 0.0, 1.0)[..., None]
    rgb = a * (1 - t) + b * t
    shade_a, shade_b = TEXTURE_PATTERN_SHADE
    rgb = rgb * (1.0 + grain[..., None]) * (shade_a + shade_b * height[..., None])
    albedo = np.rint(np.clip(rgb, 0.0, 1.0) * 255.0).astype(np.uint8)
    return albedo, normal_map(height, style.bump)
