"""Blue-noise thresholds for dithering detail densities, and detail billboards."""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from ..defaults import BILLBOARD_BLADES, BILLBOARD_FLOWERS, BLUE_NOISE_CUTOFF, BLUE_NOISE_TILE_PX

TILE = BLUE_NOISE_TILE_PX


@lru_cache(maxsize=16)
def _tile(seed: int) -> np.ndarray:
    """A TILE x TILE blue-noise threshold tile in [0, 1): white noise high-passed in
    the Fourier domain (periodic, so it tiles), then rank-equalized to a uniform
    distribution. Neighbouring thresholds differ, so a constant density dithers into
    evenly spread instances rather than clumps."""
    rng = np.random.default_rng(seed)
    white = rng.standard_normal((TILE, TILE))
    fy = np.fft.fftfreq(TILE)[:, None]
    fx = np.fft.fftfreq(TILE)[None, :]
    f = np.sqrt(fx * fx + fy * fy)
    high = np.real(np.fft.ifft2(np.fft.fft2(white) * np.clip(f / BLUE_NOISE_CUTOFF, 0, 1) ** 2))
    ranks = np.argsort(np.argsort(high, axis=None, kind="stable"), kind="stable").reshape(TILE, TILE)
    return (ranks + 0.5) / ranks.size


def blue_noise(size: int, seed: int = 0) -> np.ndarray:
    """Dithering thresholds tiled from a periodic TILE x TILE blue-noise tile.

    Parameters
    ----------
    size : int
        S, texels a side.
    seed : int
        The tile's seed (modulo 2^32).

    Returns
    -------
    (S, S) float32
        Thresholds in [0, 1), uniform over each tile.
    """
    tile = _tile(int(seed) % (2**32))
    reps = -(-size // TILE)
    return np.tile(tile, (reps, reps))[:size, :size].astype(np.float32)


def grass_billboard(kind: str, width_px: int = 64, height_px: int = 128) -> np.ndarray:
    """A billboard of grass blades or flowers, alpha-cut, deterministic per kind.

    Parameters
    ----------
    kind : str
        "flowers" adds flowers to the blades; any other name gives grass.
    width_px, height_px : int
        The picture's size W, H.

    Returns
    -------
    (H, W, 4) uint8
        sRGB and alpha (0 or 255), row 0 = top.
    """
    rng = np.random.default_rng(sum(map(ord, kind)))
    img = np.zeros((height_px, width_px, 4), np.uint8)
    yy, xx = np.mgrid[0:height_px, 0:width_px]
    for _ in range(BILLBOARD_BLADES):
        x0 = rng.uniform(0.15, 0.85) * width_px
        lean = rng.uniform(-0.25, 0.25) * width_px
        top = rng.uniform(0.05, 0.4) * height_px
        t = np.clip((height_px - yy) / max(height_px - top, 1), 0, 1)
        cx = x0 + lean * t**2
        blade = (np.abs(xx - cx) < (1.0 - t) * 2.5 + 0.6) & (yy >= top)
        green = np.array([70 + 40 * rng.random(), 120 + 60 * rng.random(), 40 + 20 * rng.random()])
        img[blade, :3] = (green * (0.6 + 0.4 * t[blade, None])).astype(np.uint8)
        img[blade, 3] = 255
    if kind == "flowers":
        for _ in range(BILLBOARD_FLOWERS):
            cx, cy = rng.uniform(0.2, 0.8) * width_px, rng.uniform(0.05, 0.35) * height_px
            petal = (xx - cx) ** 2 + (yy - cy) ** 2 < 16
            img[petal] = (*rng.choice([(240, 220, 60), (230, 90, 140), (250, 250, 250)]), 255)
    return img
