import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from sketch2scene.bundle import codecs


def test_r16_layout_is_little_endian_row_major_south_first():
    h = np.arange(33 * 33, dtype=np.uint16).reshape(33, 33)
    data = codecs.encode_r16(h)
    assert len(data) == 33 * 33 * 2
    assert data[0:2] == b"\x00\x00" and data[2:4] == b"\x01\x00"  # row 0 (south), column 0 then 1
    assert data[33 * 2 : 33 * 2 + 2] == (33).to_bytes(2, "little")  # row 1 starts after 33 samples


@given(arrays(np.uint16, (33, 33)))
@settings(max_examples=25, deadline=None)
def test_r16_round_trip(h):
    assert np.array_equal(codecs.decode_r16(codecs.encode_r16(h), 33), h)


def test_r16_rejects_wrong_size():
    with pytest.raises(ValueError):
        codecs.decode_r16(b"\x00" * 10, 33)


@given(arrays(np.float64, (5, 7, 6), elements=st.floats(0, 1e6)))
@settings(max_examples=50, deadline=None)
def test_quantize_weights_sums_to_255(w):
    q = codecs.quantize_weights(w)
    assert q.dtype == np.uint8
    assert (q.astype(int).sum(axis=-1) == 255).all()


def test_quantize_weights_largest_remainder_is_close():
    w = np.array([[1 / 3, 1 / 3, 1 / 3], [0.5, 0.25, 0.25], [0, 0, 0]])
    q = codecs.quantize_weights(w)
    assert q.tolist() == [[85, 85, 85], [127, 64, 64], [255, 0, 0]]
    rng = np.random.default_rng(0)
    w = rng.random((1000, 5))
    q = codecs.quantize_weights(w).astype(float)
    assert np.abs(q - 255 * w / w.sum(1, keepdims=True)).max() < 1.0


@given(st.integers(1, 9))
@settings(max_examples=9, deadline=None)
def test_splat_round_trip_and_north_up_rows(n_layers):
    rng = np.random.default_rng(n_layers)
    splat = codecs.quantize_weights(rng.random((16, 16, n_layers)))
    images = codecs.encode_splatmaps(splat)
    assert len(images) == (n_layers + 3) // 4
    decoded = np.concatenate([codecs.decode_splatmap(b) for b in images], axis=2)
    assert np.array_equal(decoded[:, :, :n_layers], splat)
    assert not decoded[:, :, n_layers:].any()
    # The PNG's top row is the north edge = the model's last row.
    top = np.asarray(codecs.open_png(images[0]))[0]
    assert np.array_equal(top[:, : min(4, n_layers)], splat[-1, :, : min(4, n_layers)])


def test_png_is_deterministic_and_has_no_time_chunk():
    img = np.random.default_rng(1).integers(0, 255, (32, 32, 4), dtype=np.uint8)
    a, b = codecs.png_bytes(img, "RGBA"), codecs.png_bytes(img, "RGBA")
    assert a == b and b"tIME" not in a and b"tEXt" not in a


def test_quantize_heights_clamps_and_maps_range():
    q = codecs.quantize_heights(np.array([[-1.0, 0.0, 5.0, 10.0, 11.0]]), 0.0, 10.0)
    assert q.tolist() == [[0, 0, 32768, 65535, 65535]]


def test_quantize_matches_a_reference_largest_remainder():
    rng = np.random.default_rng(5)
    w = rng.random((3000, 5)) ** 3
    w[:1000] = np.round(w[:1000], 1)  # many ties
    w[w.sum(axis=1) == 0, 2] = 1.0
    q = codecs.quantize_weights(w)
    for row, out in zip(w, q):
        scaled = row / row.sum() * 255
        base = np.floor(scaled)
        order = sorted(range(5), key=lambda k: (-(scaled[k] - base[k]), k))
        for k in order[: int(round(255 - base.sum()))]:
            base[k] += 1
        assert out.tolist() == base.astype(int).tolist()
