import numpy as np
from scipy import ndimage

from sketch2scene.terrain.filters import smooth


def test_smooth_is_close_to_an_exact_gaussian():
    rng = np.random.default_rng(0)
    a = ndimage.gaussian_filter(rng.random((300, 260)), 3) > 0.5
    for sigma in (2.0, 6.0, 13.0):
        exact = ndimage.gaussian_filter(a.astype(np.float64), sigma, mode="nearest")
        fast = smooth(a, sigma)
        assert fast.shape == a.shape and fast.dtype == np.float32
        border = int(2 * sigma)
        inner = (slice(border, -border), slice(border, -border))
        assert np.abs(fast - exact)[inner].max() < 0.03, sigma
        assert np.abs(fast - exact).max() < 0.25, sigma  # borders: clamped vs replicated edge
        assert abs(fast.mean() - exact.mean()) < 0.01
