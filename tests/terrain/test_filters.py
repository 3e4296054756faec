import numpy as np
import pytest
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


def _ridged_depth(rng, noise_m):
    """A depth map (256, 256) of smooth slopes with a crease (a ridge) and a 30 m step
    (an occlusion edge), plus white noise of noise_m, a NaN corner without depth."""
    rows, cols = np.mgrid[0:256, 0:256].astype(np.float64)
    clean = 200.0 + 0.8 * rows + 0.3 * cols + 0.6 * np.abs(cols - 90.0) + 30.0 * (rows > 170)
    clean[:20, :20] = np.nan
    return clean, clean + noise_m * rng.standard_normal(clean.shape)


def test_depth_noise_is_measured_and_clean_depth_measures_none():
    from sketch2scene.terrain.filters import depth_noise_m

    rng = np.random.default_rng(4)
    clean, noisy = _ridged_depth(rng, 0.7)
    assert depth_noise_m(noisy) == pytest.approx(0.7, rel=0.1)
    assert depth_noise_m(clean) < 0.01


def test_denoise_keeps_edges_and_creases_and_takes_the_noise_off():
    from sketch2scene.terrain.filters import denoise_depth

    rng = np.random.default_rng(5)
    clean, noisy = _ridged_depth(rng, 0.7)
    out = denoise_depth(noisy, 0.7)
    assert np.array_equal(np.isnan(out), np.isnan(clean))
    ok = np.isfinite(clean)
    err_in, err_out = (noisy - clean)[ok], (out - clean)[ok]
    assert np.std(err_out) < 0.5 * np.std(err_in)
    # The step stays a step: the rows either side keep their own side's depth.
    for r in (169, 171):
        assert np.abs(out[r] - clean[r]).mean() < 0.5
    # The crease is rounded off by less than the noise, and less than by a Gaussian
    # of the same spatial sigma.
    from sketch2scene.defaults import DENOISE_SPACE_SIGMA_PX

    rounded = abs(float(np.mean(out[30:160, 90] - clean[30:160, 90])))
    blurred = ndimage.gaussian_filter(np.nan_to_num(noisy, nan=200.0), DENOISE_SPACE_SIGMA_PX, mode="nearest")
    assert rounded < 0.7 * 0.7
    assert rounded < 0.75 * abs(float(np.mean(blurred[30:160, 90] - clean[30:160, 90])))
