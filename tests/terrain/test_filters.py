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


def test_gaussian_matches_scipy():
    from sketch2scene.terrain.filters import gaussian

    a = np.random.default_rng(1).random((97, 131)).astype(np.float32)
    for sigma in (0.7, 2.5, 3.9):
        assert np.abs(gaussian(a, sigma) - ndimage.gaussian_filter(a, sigma, mode="nearest")).max() < 1e-5


def test_distance_cells_is_the_exact_euclidean_transform():
    from sketch2scene.terrain.filters import distance_cells

    rng = np.random.default_rng(2)
    inside = ndimage.gaussian_filter(rng.random((120, 90)), 4) > 0.5
    assert inside.any() and (~inside).any()
    assert np.allclose(distance_cells(inside), ndimage.distance_transform_edt(inside), atol=1e-4)
    assert np.isinf(distance_cells(np.ones((4, 4), bool))).all()


def test_smooth_at_gives_the_bytes_of_smooth_at_those_cells():
    from sketch2scene.terrain.filters import smooth_at

    rng = np.random.default_rng(3)
    a = rng.random((203, 177)) * 40.0
    rows = np.concatenate([[0, 202, 0, 202], rng.integers(0, 203, 500)])
    cols = np.concatenate([[0, 0, 176, 176], rng.integers(0, 177, 500)])
    for sigma in (0.0, 1.5, 6.0, 13.0):  # no blur, an exact blur, blurs on blocks
        assert np.array_equal(smooth_at(a, sigma, rows, cols), smooth(a, sigma)[rows, cols]), sigma
