import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from sketch2scene.geometry.camera import OrthoCamera

angles = st.floats(1.0, 89.0)


def camera(az_deg, el_deg, w=64, h=48):
    return OrthoCamera(math.radians(az_deg), math.radians(el_deg), 0.5, (3.0, 7.0, -2.0), w, h)


@given(angles, angles, st.floats(0, 63), st.floats(0, 47), st.floats(-100, 100))
@settings(max_examples=200, deadline=None)
def test_project_inverts_unproject(az, el, col, row, depth):
    cam = camera(az, el)
    p = cam.unproject(np.array([col]), np.array([row]), np.array([depth]))
    c, r, d = cam.project(p)
    assert np.allclose([c[0], r[0], d[0]], [col, row, depth], atol=1e-7)


@given(angles, angles)
@settings(max_examples=50, deadline=None)
def test_basis_is_orthonormal_and_matches_the_spec(az, el):
    cam = camera(az, el)
    basis = np.stack([cam.right, cam.up, cam.forward])
    assert np.allclose(basis @ basis.T, np.eye(3), atol=1e-12)
    assert cam.right[1] == 0 and cam.forward[1] < 0 and cam.up[1] > 0
    a, e = math.radians(az), math.radians(el)
    assert np.allclose(cam.forward, [math.sin(a) * math.cos(e), -math.sin(e), math.cos(a) * math.cos(e)])


def test_isometric_level_ground_depth_step():
    # On level ground, depth grows by s * cot(e) per pixel up the image.
    cam = camera(45, 35.264)
    rows = np.arange(10, 20)
    # Intersect pixel rays of one column with the plane y = 0.
    x, y = cam.image_offsets_m(np.full(10, 5), rows)
    d = (cam.center_m[1] + y * math.cos(cam.elevation_rad)) / math.sin(cam.elevation_rad)
    p = cam.unproject(np.full(10, 5), rows, d)
    assert np.allclose(p[:, 1], 0)
    assert np.allclose(np.diff(d), -cam.pixel_size_m / math.tan(cam.elevation_rad))


def test_each_image_column_is_one_vertical_slice():
    cam = camera(30, 40)
    p = cam.unproject(np.full(5, 12), np.arange(5) * 7, np.linspace(-20, 20, 5))
    cols, t = cam.slice_coords(p[:, 0], p[:, 2])
    assert np.allclose(cols, 12)
