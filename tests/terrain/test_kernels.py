"""The compiled kernels against plain numpy statements of the same rule."""
import numpy as np

from sketch2scene.terrain import kernels


def test_relax_unknowns_is_a_jacobi_sweep():
    # A Jacobi sweep reads only the previous iterate; a fused or in-place loop would
    # read some of this sweep's values and differ.
    rng = np.random.default_rng(0)
    h, w = 37, 41
    field = rng.random((h, w))
    unknown = np.flatnonzero(rng.random(h * w) < 0.6)
    rows, cols = np.divmod(unknown, w)
    nbrs = [np.clip(rows - 1, 0, h - 1) * w + cols, np.clip(rows + 1, 0, h - 1) * w + cols,
            rows * w + np.clip(cols - 1, 0, w - 1), rows * w + np.clip(cols + 1, 0, w - 1)]
    want = field.reshape(-1).copy()
    for _ in range(7):
        want[unknown] = 0.25 * (want[nbrs[0]] + want[nbrs[1]] + want[nbrs[2]] + want[nbrs[3]])
    got = field.reshape(-1).copy()
    kernels.relax_unknowns(got, unknown, h, w, 7, np.empty(len(unknown)))
    assert np.array_equal(got, want)


def test_halve_masked_is_the_mean_of_known_cells():
    rng = np.random.default_rng(1)
    values, known = rng.random((9, 8)), rng.random((9, 8)) > 0.5
    coarse, coarse_known = np.empty((5, 4)), np.empty((5, 4), bool)
    kernels.halve_masked(values, known, coarse, coarse_known)
    padded_v = np.pad(np.where(known, values, 0.0), ((0, 1), (0, 0)), mode="edge")
    padded_k = np.pad(known.astype(float), ((0, 1), (0, 0)), mode="edge")
    vs = padded_v.reshape(5, 2, 4, 2).sum(axis=(1, 3))
    ks = padded_k.reshape(5, 2, 4, 2).sum(axis=(1, 3))
    assert np.array_equal(coarse_known, ks > 0)
    assert np.allclose(coarse, np.where(ks > 0, vs / np.maximum(ks, 1), 0.0))
