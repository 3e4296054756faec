"""Monocular depth kinds: each stored depth maps back to the metric depth with its
truth parameters (the formulas written out here, not taken from the module), and
the noisy kind's errors are where and as large as its options say."""
import numpy as np
import pytest

from sketch2scene.synth.monocular import KINDS, MonocularOptions, model_errors, occlusion_edges, to_metric, to_monocular


def depth_field(seed: int = 0, shape=(120, 160)) -> np.ndarray:
    """A depth map like a rendered terrain's: a ramp down the image, a near ridge
    (a discontinuity of 40 m), a patch of no hits."""
    rng = np.random.default_rng(seed)
    rows, cols = np.meshgrid(np.arange(shape[0], dtype=float), np.arange(shape[1], dtype=float), indexing="ij")
    d = -80.0 + 1.3 * rows + 5.0 * np.sin(cols / 17.0) + rng.normal(0, 0.05, shape)
    d[(rows > 60) & (rows < 80)] -= 40.0  # a ridge standing in front
    d[:8, :30] = np.nan
    return d


def invert(stored: np.ndarray, p: dict) -> np.ndarray:
    """True depth from a stored one, by the scene-format definitions."""
    if p["kind"] == "metric":
        return stored
    if p["kind"] in ("disparity", "noisy_disparity"):
        return p["A"] / (stored - p["t"]) + p["B"]  # d = A / (p - t) + B
    return p["a"] * stored + p["b"]  # d = a * p + b


@pytest.mark.parametrize("kind", ["metric", "affine", "disparity"])
def test_exact_kinds_invert_to_the_metric_depth(kind):
    d = depth_field()
    stored, params = to_monocular(d, kind, MonocularOptions(), seed=3)
    assert params["kind"] == kind
    assert np.array_equal(np.isnan(stored), np.isnan(d))
    back = invert(stored, params)
    ok = np.isfinite(d)
    assert np.abs(back[ok] - d[ok]).max() < 1e-9 * np.abs(d[ok]).max() + 1e-9
    # Through float32 storage, as the EXR writes it.
    back32 = invert(stored.astype(np.float32).astype(np.float64), params)
    assert np.abs(back32[ok] - d[ok]).max() < 1e-6 * (np.nanmax(d) - np.nanmin(d)) * 10
    assert np.allclose(to_metric(stored, params)[ok], d[ok])
    if kind != "metric":
        assert not np.allclose(stored[ok], d[ok])


def test_affine_parameters_are_random_per_seed_and_not_the_old_constants():
    d = depth_field()
    draws = {s: to_monocular(d, "affine", MonocularOptions(), seed=s)[1] for s in range(8)}
    a = np.array([p["a"] for p in draws.values()])
    b = np.array([p["b"] for p in draws.values()])
    assert (a > 0).all() and len(set(a)) == 8 and len(set(b)) == 8
    assert not any(p["a"] == 0.37 and p["b"] == -5.0 for p in draws.values())
    assert a.max() / a.min() > 2.0  # scales spread over a wide range
    assert to_monocular(d, "affine", MonocularOptions(), seed=5)[1] == draws[5]


def test_disparity_is_inverse_depth_up_to_scale_and_shift():
    d = depth_field()
    ok = np.isfinite(d)
    lo, hi = d[ok].min(), d[ok].max()
    for seed in range(10):
        stored, p = to_monocular(d, "disparity", MonocularOptions(), seed=seed)
        assert p["A"] > 0
        assert (d[ok] - p["B"] > 0).all()
        # B lies below the nearest depth by 0.5-3 depth ranges.
        assert 0.5 * (hi - lo) - 1e-9 <= lo - p["B"] <= 3.0 * (hi - lo) + 1e-9
        # Nearer is larger, as a disparity is.
        assert np.corrcoef(stored[ok], d[ok])[0, 1] < -0.9
        assert stored[ok][np.argmin(d[ok])] == stored[ok].max()


def test_noisy_affine_errors_are_bounded_and_present():
    d = depth_field()
    ok = np.isfinite(d)
    span = d[ok].max() - d[ok].min()
    opts = MonocularOptions()
    stored, p = to_monocular(d, "noisy_affine", opts, seed=4)
    assert p["kind"] == "noisy_affine" and p["a"] > 0
    err = invert(stored, p) - d
    band = np.zeros_like(ok)
    edges = occlusion_edges(d, opts.edge_jump)
    from scipy import ndimage

    band = ndimage.binary_dilation(edges, iterations=int(3 * opts.edge_blur_px) + 2)
    away = ok & ~band
    bound = (opts.warp_frac + opts.warp_scale_frac) * span + 6 * opts.noise_frac * span
    assert np.abs(err[away]).max() < bound
    # The errors are really there: the warp is smooth and of the asked size...
    assert np.sqrt(np.mean(err[away] ** 2)) > 0.2 * opts.warp_frac * span
    # ...and the edge blur mixes near and far depth at the ridge's edges.
    assert np.abs(err[ok & band]).mean() > 2 * np.abs(err[away]).mean()


def test_noisy_disparity_errors_are_made_on_the_disparity():
    d = depth_field()
    ok = np.isfinite(d)
    opts = MonocularOptions()
    stored, p = to_monocular(d, "noisy_disparity", opts, seed=4)
    clean, q = to_monocular(d, "disparity", opts, seed=4)
    # The same parameters as the clean kind's for a seed, the errors on top.
    assert p["kind"] == "noisy_disparity" and all(p[k] == q[k] for k in ("A", "t", "B"))
    err_p = stored - clean
    p_span = clean[ok].max() - clean[ok].min()
    edges = occlusion_edges(clean, opts.edge_jump)
    from scipy import ndimage

    away = ok & ~ndimage.binary_dilation(edges, iterations=int(3 * opts.edge_blur_px) + 2)
    bound = (opts.warp_frac + opts.warp_scale_frac + 6 * opts.noise_frac) * p_span
    assert np.abs(err_p[away]).max() < bound
    assert np.sqrt(np.mean(err_p[away] ** 2)) > 0.2 * opts.warp_frac * p_span
    # In meters, each pixel's error is its disparity error times dd/dp = -A / (p - t)^2
    # (to first order): the far ground, where depth changes fastest, takes the larger.
    err_m = invert(stored, p) - d
    expected = -p["A"] / (clean - p["t"]) ** 2 * err_p
    assert np.corrcoef(err_m[away], expected[away])[0, 1] > 0.99
    assert np.abs(err_m[away] - expected[away]).max() < 0.1 * np.abs(expected[away]).max()


def test_edge_blur_mixes_across_a_step_and_nowhere_else():
    d = np.zeros((40, 60))
    d[:, 30:] = 100.0
    opts = MonocularOptions(edge_blur_px=2.0, warp_frac=0.0, warp_scale_frac=0.0, noise_frac=0.0)
    out = model_errors(d, opts, np.random.default_rng(0))
    assert 10.0 < out[20, 29] < 90.0 and 10.0 < out[20, 30] < 90.0  # mixed at the step
    assert np.allclose(out[:, :20], 0.0) and np.allclose(out[:, 40:], 100.0)  # exact a few pixels away
    assert (np.diff(out[20]) >= -1e-9).all()  # a blur, not a ringing filter


def test_noise_and_warp_strengths_follow_the_options():
    d = depth_field()
    ok = np.isfinite(d)
    span = d[ok].max() - d[ok].min()
    quiet = MonocularOptions(edge_blur_px=0.0, warp_frac=0.0, warp_scale_frac=0.0, noise_frac=0.01)
    err = model_errors(d, quiet, np.random.default_rng(1)) - d
    assert np.std(err[ok]) == pytest.approx(0.01 * span, rel=0.05)
    warp = MonocularOptions(edge_blur_px=0.0, warp_frac=0.03, warp_scale_frac=0.0, noise_frac=0.0)
    err = model_errors(d, warp, np.random.default_rng(1)) - d
    assert np.abs(err[ok]).max() == pytest.approx(0.03 * span, rel=0.05)
    # Low frequency (wavelength half the image width): neighbours differ by a small part of the amplitude.
    assert np.nanmax(np.abs(np.diff(err, axis=1))) < 0.1 * np.abs(err[ok]).max()


def test_unknown_kind_is_refused():
    with pytest.raises(ValueError, match="depth kind"):
        to_monocular(depth_field(), "relative", MonocularOptions(), seed=0)
    assert KINDS == ("metric", "affine", "disparity", "noisy_affine", "noisy_disparity")
