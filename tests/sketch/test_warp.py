"""Sketch -> ground: the iso warp follows the scene-format camera (checked with the
synthetic renderer's own camera formulas), the picture lies on the terrain, and the
top view is a north-up map."""
import math

import numpy as np
import pytest

from sketch2scene.defaults import SketchOptions
from sketch2scene.sketch.files import Sketch
from sketch2scene.sketch.warp import sketch_camera, warp_to_ground
from sketch2scene.synth.render import camera_vectors


def _sketch(h, w, blobs):
    masks = np.zeros((1, h, w), bool)
    for r, c, rad in blobs:
        yy, xx = np.mgrid[0:h, 0:w]
        masks[0] |= (yy - r) ** 2 + (xx - c) ** 2 <= rad * rad
    return Sketch("t.png", ["water"], masks, "0" * 64)


@pytest.mark.parametrize("az, el, hw", [(45.0, 35.264, (512, 512)), (30.0, 40.0, (400, 640)), (0.0, 30.0, (300, 300))])
def test_iso_blob_lands_where_its_ray_meets_the_ground(az, el, hw):
    h, w = hw
    opts = SketchOptions(azimuth_deg=az, elevation_deg=el, grid_resolution=513)
    r, c = int(h * 0.4), int(w * 0.7)
    layout = warp_to_ground(_sketch(h, w, [(r, c, 6)]), opts)
    cam = sketch_camera((h, w), opts)
    f, right, up = camera_vectors(math.radians(az), math.radians(el))
    # Pixel center (c, r) on the image plane, moved along f to y = 0.
    p = np.asarray(cam.center_m) + ((c + 0.5) - w / 2) * cam.pixel_size_m * right + (h / 2 - (r + 0.5)) * cam.pixel_size_m * up
    p = p - p[1] / f[1] * f
    xx, zz = layout.cell_centers()
    m = layout.mask("water")
    assert m.any()
    assert abs(xx[m].mean() - p[0]) < 1.5 * layout.cell_m and abs(zz[m].mean() - p[2]) < 1.5 * layout.cell_m


def test_whole_picture_lies_on_the_terrain_and_covers_much_of_it():
    opts = SketchOptions()
    layout = warp_to_ground(_sketch(512, 512, []), opts)
    seen = layout.seen
    assert not seen[0].any() and not seen[-1].any() and not seen[:, 0].any() and not seen[:, -1].any()
    assert 0.3 < seen.mean() < 0.6


def test_relief_moves_the_warp_toward_the_camera():
    opts = SketchOptions(grid_resolution=257)
    sk = _sketch(256, 256, [(128, 128, 8)])
    flat = warp_to_ground(sk, opts)
    raised = warp_to_ground(sk, opts, np.full((257, 257), 10.0))
    xx, zz = flat.cell_centers()
    f, _, _ = camera_vectors(math.radians(45.0), math.radians(35.264))
    horizontal = np.array([f[0], f[2]]) / math.hypot(f[0], f[2])
    shift = np.array([xx[raised.mask("water")].mean() - xx[flat.mask("water")].mean(),
                      zz[raised.mask("water")].mean() - zz[flat.mask("water")].mean()])
    # Ground 10 m up is seen 10 / tan(e) m nearer the camera.
    assert shift @ horizontal == pytest.approx(-10.0 / math.tan(math.radians(35.264)), abs=2 * flat.cell_m)


def test_top_view_is_north_up_and_padded_square():
    opts = SketchOptions(view="top", grid_resolution=129)
    layout = warp_to_ground(_sketch(100, 200, [(10, 190, 5)]), opts)  # near the top-right (north-east) corner
    xx, zz = layout.cell_centers()
    m = layout.mask("water")
    assert xx[m].mean() > 80 and zz[m].mean() > 20
    assert layout.seen[:, 64].sum() == pytest.approx(129 / 2, abs=2), "a 2:1 map fills the middle half north-south"
