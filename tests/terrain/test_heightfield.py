import math

import numpy as np
import pytest

from sketch2scene.geometry.camera import OrthoCamera
from sketch2scene.terrain.heightfield import build_slices, fill_holes, sample_bev

from . import reference_heightfield


def test_fill_holes_keeps_known_cells_and_is_smooth():
    rng = np.random.default_rng(0)
    z, x = np.mgrid[0:129, 0:129] / 128.0
    truth = 3 * x + 2 * z  # harmonic: the membrane reproduces it exactly
    known = rng.random((129, 129)) > 0.3
    known[40:90, 30:100] = False  # a big hidden region
    filled = fill_holes(np.where(known, truth, np.nan), known, iterations=60)
    assert np.array_equal(filled[known], truth[known])
    assert np.abs(filled - truth).max() < 0.05
    assert np.isfinite(filled).all()


def test_fill_holes_no_step_at_region_edges():
    known = np.ones((65, 65), bool)
    known[20:45, 20:45] = False
    values = np.where(known, 10.0, np.nan)
    filled = fill_holes(values, known, iterations=40)
    assert np.allclose(filled, 10.0, atol=1e-6)


def test_sample_bev_recovers_an_analytic_slope_exactly():
    cam = OrthoCamera(math.radians(45), math.radians(35.264), 0.5, (0.0, 0.0, 0.0), 160, 120)
    # Ground y = 0.1 x + 0.05 z: intersect every pixel ray analytically.
    rows, cols = np.mgrid[0:120, 0:160]
    x_off, y_off = cam.image_offsets_m(cols, rows)
    o = x_off[..., None] * cam.right + y_off[..., None] * cam.up
    n = np.array([-0.1, 1.0, -0.05])
    d = -(o @ n) / (cam.forward @ n)
    slices = build_slices(cam, d, np.ones_like(d, bool))
    xs, zs = np.meshgrid(np.linspace(-15, 15, 31), np.linspace(-15, 15, 31))
    bev = sample_bev(slices, cam, xs[0], zs[:, 0], max_gap_m=5.0)
    assert np.isfinite(bev.height_m).all()
    assert np.allclose(bev.height_m, 0.1 * xs + 0.05 * zs, atol=1e-6)
    assert (bev.source_px >= 0).all()


def _rough_scene(seed: int):
    """A camera and the depth of a bumpy, partly occluding terrain with holes (NaN)
    and noisy depth (so some columns arrive out of order)."""
    rng = np.random.default_rng(seed)
    cam = OrthoCamera(math.radians(45 + 20 * rng.random()), math.radians(30 + 10 * rng.random()), 0.4,
                      (0.0, 0.0, 0.0), 120, 90)
    rows, cols = np.mgrid[0:90, 0:120]
    d = 40 + 8 * np.sin(cols / 9.0) * np.cos(rows / 7.0) + 3 * rng.random((90, 120))
    d[rng.random(d.shape) < 0.05] = np.nan
    d[:, 50:53] = np.nan  # empty columns
    return cam, d


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_sample_bev_matches_the_numpy_reference(seed):
    cam, d = _rough_scene(seed)
    valid = np.isfinite(d)
    rows, cols = np.nonzero(valid)
    p = cam.unproject(cols, rows, d[rows, cols])
    xs = np.linspace(p[:, 0].min(), p[:, 0].max(), 97)
    zs = np.linspace(p[:, 2].min(), p[:, 2].max(), 89)
    X, Z = np.meshgrid(xs, zs)
    got = sample_bev(build_slices(cam, d, valid), cam, xs, zs, max_gap_m=1.2)
    want = reference_heightfield.sample_bev(reference_heightfield.build_slices(cam, d, valid), cam, X, Z, max_gap_m=1.2)
    assert np.array_equal(np.isfinite(got.height_m), np.isfinite(want.height_m))
    assert 0.2 < np.isfinite(got.height_m).mean() < 0.95  # both gaps and samples exercised
    finite = np.isfinite(want.height_m)
    assert np.allclose(got.height_m[finite], want.height_m[finite], atol=1e-7)
    assert np.array_equal(got.visible, finite)
    # Nearest source of the visible vertices: equal but where the two samples are
    # equally near (float ties); hidden vertices have none.
    assert (got.source_px[finite] == want.source_px[finite]).mean() > 0.999
    assert (got.source_px[~finite] == -1).all()


def test_build_slices_sorts_each_column_by_t():
    cam, d = _rough_scene(3)
    s = build_slices(cam, d, np.isfinite(d))
    assert s.counts.tolist() == np.isfinite(d).sum(axis=0).tolist()
    for c in range(d.shape[1]):
        t = s.t_m[c, 1 : s.counts[c] + 1]
        assert (np.diff(t) >= 0).all()
        rows = s.src[c, : s.counts[c]] // d.shape[1]
        assert sorted(rows.tolist()) == np.flatnonzero(np.isfinite(d[:, c])).tolist()
