import numpy as np
import pytest

from sketch2scene.usd.polygon import triangulate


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
