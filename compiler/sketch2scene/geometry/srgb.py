"""The sRGB transfer curve (IEC 61966-2-1) both ways: a float gives a float, an
array an array of its float type."""
from __future__ import annotations

import numpy as np


def srgb_to_linear(c):
    """sRGB-encoded 0..1 -> linear light 0..1.

    Parameters
    ----------
    c : float or array of float
        Encoded values; an array keeps its float type (float32 stays float32).

    Returns
    -------
    float or array
        Linear values, same shape.
    """
    if np.ndim(c) == 0 and not isinstance(c, np.ndarray):
        c = float(c)
        return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4
    c = np.asarray(c)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def linear_to_srgb(c):
    """Linear light -> sRGB-encoded 0..1; values outside 0..1 are clipped first.

    Parameters
    ----------
    c : float or array of float
        Linear values; an array keeps its float type.

    Returns
    -------
    float or array
        Encoded values in 0..1, same shape.
    """
    if np.ndim(c) == 0 and not isinstance(c, np.ndarray):
        c = min(max(float(c), 0.0), 1.0)
        return 12.92 * c if c <= 0.0031308 else 1.055 * c ** (1 / 2.4) - 0.055
    c = np.clip(c, 0.0, 1.0)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1 / 2.4) - 0.055)
