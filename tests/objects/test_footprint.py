"""The box fit's fused loss against the numpy coverage it replaces."""
import numpy as np


def test_coverage_error_matches_the_soft_coverage_it_fuses():
    from sketch2scene.objects.footprint import _coverage_error, _soft_coverage

    rng = np.random.default_rng(4)
    hull = np.array([[0.0, 0.0], [10.0, 1.0], [12.0, 8.0], [3.0, 11.0], [-1.0, 6.0]])  # counter-clockwise
    px, py = rng.uniform(-5, 15, 500), rng.uniform(-5, 15, 500)
    target, weight = (rng.random(500) > 0.5).astype(float), rng.random(500)
    want = float(np.sum(weight * (_soft_coverage(hull, px, py, 0.6) - target) ** 2))
    assert np.isclose(_coverage_error(hull, px, py, 0.6, weight, target), want, rtol=1e-12)
