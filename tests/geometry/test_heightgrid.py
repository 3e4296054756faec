"""Height grids: normals against numpy's gradient and norm; cells as quads and
triangles that face up and cover each cell once."""
import numpy as np
import pytest

from sketch2scene.geometry.heightgrid import grid_quads, grid_triangles, heightfield_normals


def _numpy_normals(h, dx, dz):
    gz, gx = np.gradient(h, dz, dx)
    n = np.stack([-gx, np.ones_like(gx), -gz], axis=-1)
    return n / np.linalg.norm(n, axis=-1, keepdims=True)


@pytest.mark.parametrize("shape", [(2, 2), (3, 5), (64, 65), (129, 17)])
def test_heightfield_normals_are_numpys_gradient_normals(shape):
    h = np.random.default_rng(shape[0]).normal(size=shape).cumsum(0).cumsum(1) * 0.3
    want = _numpy_normals(h, 0.39, 0.41)
    np.testing.assert_array_equal(heightfield_normals(h, 0.39, 0.41), want)  # same operations, same bits
    np.testing.assert_array_equal(heightfield_normals(h, 0.39, 0.41, np.float32), want.astype(np.float32))


def _grid_xz(n_rows, n_cols):
    z, x = np.meshgrid(np.arange(n_rows, dtype=float), np.arange(n_cols, dtype=float) * 1.5, indexing="ij")
    return np.stack([x.ravel(), z.ravel()], -1)


@pytest.mark.parametrize("diagonal", ["sw-ne", "nw-se"])
def test_grid_triangles_face_up_and_tile_every_cell(diagonal):
    xz = _grid_xz(4, 6)
    tris = grid_triangles(4, 6, diagonal)
    assert tris.shape == (2 * 3 * 5, 3)
    a, b, c = xz[tris[:, 0]], xz[tris[:, 1]], xz[tris[:, 2]]
    cross = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    assert (cross < 0).all()  # clockwise in (x, z): +Y up in the Unity frame
    np.testing.assert_allclose(-0.5 * cross, 0.5 * 1.5)  # two halves of every 1.5 m^2 cell
    # Each cell's two triangles share exactly the chosen diagonal.
    half = len(tris) // 2
    shared = [sorted(set(tris[k]) & set(tris[k + half])) for k in range(half)]
    q = grid_quads(4, 6)
    want = [sorted(cell[[0, 2]] if diagonal == "sw-ne" else cell[[1, 3]]) for cell in q]
    assert shared == want


def test_grid_quads_face_up():
    xz = _grid_xz(3, 3)
    q = grid_quads(3, 3)
    a, b, d = xz[q[:, 0]], xz[q[:, 1]], xz[q[:, 3]]
    assert ((b[:, 0] - a[:, 0]) * (d[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (d[:, 0] - a[:, 0]) < 0).all()
    with pytest.raises(ValueError):
        grid_triangles(3, 3, "ne-sw")
