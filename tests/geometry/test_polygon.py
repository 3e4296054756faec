import numpy as np
import pytest

from sketch2scene.geometry.polygon import polygon_cover, polygon_mask, triangulate


def _signed_area(p):
    return 0.5 * float(np.dot(p[:, 0], np.roll(p[:, 1], -1)) - np.dot(p[:, 1], np.roll(p[:, 0], -1)))


@pytest.mark.parametrize("reverse", [False, True])
def test_triangulates_a_concave_outline_clockwise_with_its_exact_area(reverse):
    # A star: concave, 40 vertices.
    k = np.arange(40)
    r = np.where(k % 2 == 0, 10.0, 4.0)
    p = np.stack([r * np.cos(k * np.pi / 20), r * np.sin(k * np.pi / 20)], -1)
    if reverse:
        p = p[::-1].copy()
    tris = triangulate(p)
    assert tris.shape == (38, 3)
    a, b, c = p[tris[:, 0]], p[tris[:, 1]], p[tris[:, 2]]
    cross = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    assert (cross < 0).all()  # clockwise in (x, z) = +Y up in Unity
    assert np.isclose(-0.5 * cross.sum(), abs(_signed_area(p)))


def test_degenerate_outlines_give_no_triangles():
    assert triangulate(np.zeros((2, 2))).shape == (0, 3)
    assert triangulate(np.array([[0, 0], [1, 1], [2, 2]], float)).shape == (0, 3)  # collinear


def _crossing_test(rows, cols, shape):
    """Independent even-odd test of every grid point against the polygon's edges."""
    r, c = np.mgrid[0:shape[0], 0:shape[1]].astype(float)
    inside = np.zeros(shape, bool)
    n = len(rows)
    for k in range(n):
        r0, c0, r1, c1 = rows[k], cols[k], rows[(k + 1) % n], cols[(k + 1) % n]
        spans = (r0 > r) != (r1 > r)
        with np.errstate(divide="ignore", invalid="ignore"):
            cx = c0 + (r - r0) * (c1 - c0) / (r1 - r0)
        inside ^= spans & (c < cx)
    return inside


def test_polygon_mask_is_the_points_inside():
    rng = np.random.default_rng(7)
    for _ in range(20):
        ang = np.sort(rng.uniform(0, 2 * np.pi, 9))
        rad = rng.uniform(3, 14, 9)
        rows, cols = 20.3 + rad * np.sin(ang), 17.7 + rad * np.cos(ang)
        got = polygon_mask(rows, cols, (40, 36))
        want = _crossing_test(rows, cols, (40, 36))
        # Points exactly on an edge may go either way in the crossing test; off the
        # outline the two agree.
        assert (got != want).sum() <= 2
        assert got[want].all() or (got != want).sum() <= 2


def _skimage_mask(rows, cols, shape):
    from skimage.draw import polygon

    mask = np.zeros(shape, bool)
    rr, cc = polygon(rows, cols, shape)
    mask[rr, cc] = True
    return mask


def test_polygon_mask_equals_skimage_on_stars_grid_vertices_self_crossings_and_clipped_outlines():
    rng = np.random.default_rng(11)
    shape = (60, 66)
    for k in range(240):
        n = int(rng.integers(3, 40))
        ang = np.sort(rng.uniform(0, 2 * np.pi, n))
        rad = rng.uniform(2, 30, n)
        rows, cols = rng.uniform(-10, 70) + rad * np.sin(ang), rng.uniform(-10, 76) + rad * np.cos(ang)
        if k % 3 == 0:  # vertices on grid points and half-cells: outline through grid points
            rows, cols = np.rint(rows * 2) / 2, np.rint(cols * 2) / 2
        if k % 5 == 0:  # self-crossing
            rows, cols = rng.uniform(-5, 65, n), rng.uniform(-5, 71, n)
        assert np.array_equal(polygon_mask(rows, cols, shape), _skimage_mask(rows, cols, shape)), k
    assert not polygon_mask(np.array([1.0, 2.0]), np.array([1.0, 2.0]), shape).any()
    assert not polygon_mask(np.array([100.0, 100, 120]), np.array([1.0, 9, 5]), shape).any()


def test_polygon_cover_holds_the_inside_and_a_rim_at_most_a_cell_wide():
    rows, cols = np.array([3.2, 3.2, 15.6, 15.6]), np.array([2.4, 20.5, 20.5, 2.4])
    cover = polygon_cover(rows, cols, (20, 24))
    inside = polygon_mask(rows, cols, (20, 24))
    assert cover[inside].all()
    r, c = np.nonzero(cover)
    assert r.min() >= 2 and r.max() <= 16 and c.min() >= 1 and c.max() <= 21
    assert not polygon_cover(rows + 100, cols, (20, 24)).any()  # clipped to the grid
