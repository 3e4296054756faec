"""The minimum-area rectangle: a drawn rectangle's cells give back its pose, and on
random points no rotation encloses them in less area (brute force over angles)."""
import math

import numpy as np
import pytest

from sketch2scene.geometry.planar import min_area_rect


def _rect_points(cx, cz, ang, length, width, step=0.4):
    u, v = np.meshgrid(np.arange(-length / 2, length / 2 + 1e-9, step), np.arange(-width / 2, width / 2 + 1e-9, step))
    uv = np.stack([u.ravel(), v.ravel()], -1)
    rot = np.array([[math.cos(ang), -math.sin(ang)], [math.sin(ang), math.cos(ang)]])
    return uv @ rot.T + [cx, cz]


@pytest.mark.parametrize("ang", [0.0, 0.3, -1.2, 2.5])
def test_a_rectangles_points_give_back_its_pose(ang):
    pts = _rect_points(12.0, -7.0, ang, 9.6, 4.0)
    (cx, cz), a, length, width = min_area_rect(pts)
    assert abs(cx - 12.0) < 1e-9 and abs(cz + 7.0) < 1e-9
    assert sorted([length, width]) == pytest.approx([4.0, 9.6], abs=1e-9)
    axis = (math.cos(a), math.sin(a))
    # The first axis is the one `length` runs along.
    along = np.abs((pts - [cx, cz]) @ axis).max() * 2
    assert along == pytest.approx(length, abs=1e-9)
    assert min(abs(math.sin(a - ang)), abs(math.cos(a - ang))) < 1e-9  # a side of the drawn rectangle


def test_no_rotation_encloses_random_points_in_less_area():
    rng = np.random.default_rng(3)
    angles = np.linspace(0, math.pi / 2, 2001)
    for _ in range(20):
        pts = rng.normal(size=(int(rng.integers(3, 30)), 2)) * rng.uniform(1, 20) + rng.uniform(-50, 50, 2)
        (cx, cz), a, length, width = min_area_rect(pts)
        d = pts - [cx, cz]
        u, v = d @ [math.cos(a), math.sin(a)], d @ [-math.sin(a), math.cos(a)]
        assert np.abs(u).max() <= length / 2 + 1e-9 and np.abs(v).max() <= width / 2 + 1e-9  # it encloses them
        c, s = np.cos(angles)[:, None], np.sin(angles)[:, None]
        x, y = pts[:, 0] * c + pts[:, 1] * s, -pts[:, 0] * s + pts[:, 1] * c
        brute = (np.ptp(x, axis=1) * np.ptp(y, axis=1)).min()
        assert length * width <= brute + 1e-9


def test_degenerate_points_give_their_axis_aligned_box():
    (cx, cz), a, length, width = min_area_rect(np.array([[0.0, 0.0], [2.0, 1.0], [4.0, 2.0]]))
    assert (cx, cz, a, length, width) == (2.0, 1.0, 0.0, 4.0, 2.0)
    assert min_area_rect(np.array([[1.0, 1.0], [1.0, 1.0]])) == ((1.0, 1.0), 0.0, 0.0, 0.0)
