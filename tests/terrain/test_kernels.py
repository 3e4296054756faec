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


def _splat_fields(rng, n_layers, side, blur_sigma):
    """Layer shares of a random class map, blurred: solid interiors, 2-3 layer seams."""
    import cv2

    coarse = rng.integers(0, n_layers, (side // 6 + 2, side // 6 + 2))
    classes = cv2.resize(coarse.astype(np.uint8), (side, side), interpolation=cv2.INTER_NEAREST)
    fields = np.stack([(classes == li).astype(np.float32) for li in range(n_layers)])
    if blur_sigma:
        fields = np.stack([cv2.GaussianBlur(f, (0, 0), blur_sigma) for f in fields])
    return fields


def _texel_splat_numpy(fields, k, vertex_res, a):
    """The splat rule in numpy: field rows blended in float32 at each texel row, then
    across columns in float64, then quantize_weights (largest remainder to 255)."""
    from sketch2scene.bundle.codecs import quantize_weights

    n_layers, fh, fw = fields.shape

    def taps(n_texels, n):
        v = (np.arange(n_texels) + 0.5) / n_texels * (vertex_res - 1)
        x = np.clip((v + 0.5) / k - 0.5, 0.0, n - 1.0)
        i0 = np.minimum(x.astype(np.int64), max(n - 2, 0))
        return x - i0, i0, np.minimum(i0 + 1, n - 1)

    fr, r0, r1 = taps(a, fh)
    fc, c0, c1 = taps(a, fw)
    f64 = fields.astype(np.float64)
    rows = (f64[:, r0, :] * (1 - fr)[None, :, None] + f64[:, r1, :] * fr[None, :, None]).astype(np.float32)
    rows = rows.astype(np.float64)
    w = rows[:, :, c0] * (1 - fc) + rows[:, :, c1] * fc  # (L, A, A)
    return quantize_weights(np.moveaxis(w, 0, -1))


import pytest  # noqa: E402


@pytest.mark.parametrize("n_layers,side,k,vertex_res,a,blur", [
    (5, 97, 1, 97, 96, 2.0),     # one field sample per vertex
    (6, 41, 5, 201, 200, 1.5),   # block means, wide blend
    (3, 64, 2, 127, 160, 0.0),   # unblurred, texels finer than vertices
    (9, 50, 1, 50, 49, 3.0),     # more layers than fit one mask byte
])
def test_texel_splat_is_the_numpy_rule(n_layers, side, k, vertex_res, a, blur):
    rng = np.random.default_rng(side)
    fields = _splat_fields(rng, n_layers, side, blur)
    got = np.zeros((a, a, n_layers), np.uint8)  # the kernel writes the non-zero weights only
    kernels.texel_splat(np.ascontiguousarray(fields), k, vertex_res, got)
    want = _texel_splat_numpy(fields, k, vertex_res, a)
    assert np.array_equal(got, want)
    assert (got.sum(axis=2, dtype=np.int64) == 255).all()


@pytest.mark.parametrize("units,want", [
    ((127.5, 127.5), (128, 127)),                     # two layers: half up gives 256
    ((100.4, 100.4, 54.2), (101, 100, 54)),           # three: one unit, two equal remainders
    ((60.4, 60.4, 60.4, 73.8), (61, 60, 60, 74)),     # four (the general path): two units
])
def test_texel_splat_gives_tied_units_to_the_lower_layer(units, want):
    # Equal shares give exactly equal remainders: the tie rule decides every texel.
    n = len(units)
    fields = np.stack([np.full((9, 9), u / 255.0, np.float32) for u in units] + [np.zeros((9, 9), np.float32)])
    got = np.zeros((8, 8, n + 1), np.uint8)
    kernels.texel_splat(fields, 1, 9, got)
    assert np.array_equal(got, _texel_splat_numpy(fields, 1, 9, 8))
    assert (got.reshape(-1, n + 1) == np.array(want + (0,), np.uint8)).all()


@pytest.mark.parametrize("k", [1, 2, 5])
def test_block_layer_shares_count_each_block(k):
    rng = np.random.default_rng(k)
    coarse = rng.integers(0, 4, (6, 6)).astype(np.uint8)
    classes = np.kron(coarse, np.ones((4, 4), np.uint8))[:23, :22]  # runs of one class, odd edges
    classes[rng.random(classes.shape) < 0.1] = 4  # and speckles
    side_r, side_c = -(-23 // k), -(-22 // k)
    padded = np.pad(classes, ((0, side_r * k - 23), (0, side_c * k - 22)), mode="edge")
    # Classes 0 and 3 in layer 0, 1 in layer 1, 2 and 4 in layer 2.
    layer_of_class = np.array([0, 1, 2, 0, 2])
    one_hot = layer_of_class[padded][None] == np.arange(3)[:, None, None]
    want = one_hot.reshape(3, side_r, k, side_c, k).sum(axis=(2, 4)) / k**2
    got = np.empty((3, side_r, side_c), np.float32)
    kernels.block_layer_shares(np.ascontiguousarray(classes), layer_of_class, k, got)
    assert np.allclose(got, want, rtol=0, atol=1e-6)


@pytest.mark.parametrize("n_classes", [7, 64, 200])  # a bit mask, and flags past 63
def test_class_presence_finds_every_class(n_classes):
    classes = np.zeros((37, 41), np.uint8)
    classes[36, 40], classes[0, 17], classes[20, 3] = 5, 2, n_classes - 1
    want = np.zeros(n_classes, bool)
    want[[0, 2, 5, n_classes - 1]] = True
    assert kernels.class_presence(classes, n_classes).tolist() == want.tolist()

