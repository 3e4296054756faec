"""Smoothing whose cost does not grow with the kernel width (meters stay meters at
any heightmap resolution, so kernels in cells grow with it)."""
from __future__ import annotations

import numpy as np
from scipy import ndimage

BOX_PASSES = 3
EXACT_BELOW_SIGMA = 4.0


def smooth(a: np.ndarray, sigma_cells: float) -> np.ndarray:
    """Gaussian-like blur of a 2-D array with edge-replicating borders.

    Small sigmas use an exact Gaussian; larger ones three running-box passes of
    matched variance (central limit: within a few percent of a Gaussian), O(N)."""
    if sigma_cells <= 0:
        return np.asarray(a, dtype=np.float32)
    a = np.asarray(a, dtype=np.float32)
    if sigma_cells < EXACT_BELOW_SIGMA:
        return ndimage.gaussian_filter(a, sigma_cells, mode="nearest")
    # n boxes of odd width w have variance n * (w^2 - 1) / 12.
    width = int(round(np.sqrt(12.0 * sigma_cells**2 / BOX_PASSES + 1.0)))
    width += 1 - width % 2
    out = a
    for _ in range(BOX_PASSES):
        out = ndimage.uniform_filter(out, size=width, mode="nearest")
    return out
