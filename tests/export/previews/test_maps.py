"""Map previews: the water tint covers the pixels inside the outlines, and beyond
them only pixels the outline passes through."""
import dataclasses

import numpy as np
from skimage.measure import points_in_poly

from sketch2scene.examples import example_bundle
from sketch2scene.export.previews.maps import _world_to_px, heightmap_preview, placements_preview


def _distance_to_outline_px(points: np.ndarray, outline: np.ndarray) -> np.ndarray:
    """Distance (N,) from points (N, 2) to the closed polyline outline (M, 2)."""
    a, b = outline, np.roll(outline, -1, axis=0)
    ab = b - a
    t = np.clip(((points[:, None] - a) * ab).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-12), 0, 1)
    return np.linalg.norm(points[:, None] - (a + t[..., None] * ab), axis=-1).min(axis=1)


def test_water_tint_covers_the_pixels_inside_the_outline():
    bundle = example_bundle(resolution=129, n_prefabs=0, n_trees=0, with_details=False, with_water=True)
    dry = dataclasses.replace(bundle, water=[])
    n = 200
    # Pixel (i, j) has its center at (row i, column j) in _world_to_px's coordinates
    # (the drawing convention of skimage and OpenCV alike).
    i, j = np.mgrid[0:n, 0:n]
    centers = np.column_stack([i.ravel(), j.ravel()]).astype(float)
    inside = np.zeros(n * n, bool)
    near = np.full(n * n, np.inf)
    for w in bundle.water:
        pts = np.asarray(w.outline_m)
        outline = np.column_stack(_world_to_px(bundle, pts[:, 0], pts[:, 1], n))
        inside |= points_in_poly(centers, outline)
        near = np.minimum(near, _distance_to_outline_px(centers, outline))
    assert inside.sum() > 300  # a lake of some size
    for draw in (heightmap_preview, placements_preview):
        tinted = (draw(bundle, n) != draw(dry, n)).any(axis=-1).ravel()
        assert tinted[inside].all(), draw.__name__
        assert (near[tinted & ~inside] < 1.0).all(), draw.__name__  # only pixels on the outline itself
