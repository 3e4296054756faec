"""The accuracy oracle's own measures, on surfaces whose answer is known by construction."""
from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

from sketch2scene.synth.evaluate import cross_view_roughness


def _streaks(n: int, azimuth_deg: float, width_cells: float, rng: np.random.Generator) -> np.ndarray:
    """Random ridges running along the horizontal view direction of a camera at azimuth_deg
    (x east = columns, z north = rows; the view runs along (sin a, cos a) in (x, z))."""
    a = np.radians(azimuth_deg)
    z, x = np.mgrid[0:n, 0:n].astype(float)
    across = x * np.cos(a) - z * np.sin(a)  # constant along the view
    profile = ndimage.gaussian_filter1d(rng.standard_normal(4 * n), width_cells / 4.0, mode="wrap")
    return np.interp(across, np.arange(-2 * n, 2 * n), profile)


@pytest.mark.parametrize("azimuth_deg", [0.0, 45.0, 70.0, 225.0])
def test_streaks_along_the_view_are_rough_across_it(azimuth_deg):
    rng = np.random.default_rng(3)
    h = _streaks(160, azimuth_deg, 8.0, rng)
    sel = np.zeros(h.shape, bool)
    sel[20:-20, 20:-20] = True
    assert cross_view_roughness(h, sel, azimuth_deg) > 10.0
    # Seen from 90 degrees round, the same ridges run across the view.
    assert cross_view_roughness(h, sel, azimuth_deg + 90.0) < 0.1


def test_ground_without_a_direction_scores_about_one():
    rng = np.random.default_rng(5)
    h = ndimage.gaussian_filter(rng.standard_normal((200, 200)), 3.0)
    sel = np.zeros(h.shape, bool)
    sel[20:-20, 20:-20] = True
    for azimuth_deg in (0.0, 30.0, 45.0, 135.0):
        assert 0.85 < cross_view_roughness(h, sel, azimuth_deg) < 1.15


def test_no_cell_selected_is_nan():
    assert np.isnan(cross_view_roughness(np.zeros((8, 8)), np.zeros((8, 8), bool), 45.0))
