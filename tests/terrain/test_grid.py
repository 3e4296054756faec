"""The terrain grid: normals of a heightfield against numpy's gradient and norm."""
import numpy as np
import pytest

from sketch2scene.terrain.grid import terrain_normals


def _numpy_normals(h, dx, dz):
    gz, gx = np.gradient(h, dz, dx)
    n = np.stack([-gx, np.ones_like(gx), -gz], axis=-1)
    return n / np.linalg.norm(n, axis=-1, keepdims=True)


@pytest.mark.parametrize("shape", [(2, 2), (3, 5), (64, 65), (129, 17)])
def test_terrain_normals_are_numpys_gradient_normals(shape):
    h = np.random.default_rng(shape[0]).normal(size=shape).cumsum(0).cumsum(1) * 0.3
    want = _numpy_normals(h, 0.39, 0.41)
    np.testing.assert_array_equal(terrain_normals(h, 0.39, 0.41), want)  # same operations, same bits
    np.testing.assert_array_equal(terrain_normals(h, 0.39, 0.41, np.float32), want.astype(np.float32))
