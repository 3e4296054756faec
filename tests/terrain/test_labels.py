import numpy as np
from scipy import ndimage

from sketch2scene.terrain.labels import labels_from_sources


def test_labels_come_from_the_nearest_visible_vertex():
    rng = np.random.default_rng(0)
    r, h, w = 80, 50, 60
    visible = ndimage.gaussian_filter(rng.random((r, r)), 3) > 0.48
    assert 0.2 < visible.mean() < 0.8
    source = np.where(visible, rng.integers(0, h * w, (r, r)), -1)
    labels_px = rng.integers(0, 7, (h, w), dtype=np.uint8)
    basemap = rng.integers(0, 256, (h, w, 3), dtype=np.uint8)
    cls, col = labels_from_sources(visible, source, labels_px, basemap)
    # Visible vertices: their own source pixel's class and color.
    assert np.array_equal(cls[visible], labels_px.reshape(-1)[source[visible]])
    assert np.array_equal(col[visible], basemap.reshape(-1, 3)[source[visible]])
    # Hidden ones: a visible vertex's, at (nearly) the nearest distance.
    dist, (ir, ic) = ndimage.distance_transform_edt(~visible, return_indices=True)
    rows, cols = np.nonzero(~visible)
    for y, x in zip(rows[::7], cols[::7]):
        vy, vx = np.nonzero(visible & (labels_px.reshape(-1)[np.maximum(source, 0)] == cls[y, x]))
        assert len(vy)
        best = np.hypot(vy - y, vx - x).min()
        assert best <= dist[y, x] * 1.03 + 1e-9


def test_all_visible_is_the_identity():
    visible = np.ones((5, 5), bool)
    source = np.arange(25).reshape(5, 5)
    labels_px = np.arange(25, dtype=np.uint8).reshape(5, 5)
    cls, col = labels_from_sources(visible, source, labels_px, np.zeros((5, 5, 3), np.uint8))
    assert np.array_equal(cls, labels_px)
