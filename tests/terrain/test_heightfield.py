import math

import numpy as np

from sketch2scene.geometry.camera import OrthoCamera
from sketch2scene.terrain.heightfield import build_slices, fill_holes, sample_bev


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
    bev = sample_bev(slices, cam, xs, zs, max_gap_m=5.0)
    assert np.isfinite(bev.height_m).all()
    assert np.allclose(bev.height_m, 0.1 * xs + 0.05 * zs, atol=1e-6)
    assert (bev.source_px >= 0).all()
