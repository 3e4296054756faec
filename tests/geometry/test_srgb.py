"""The sRGB curve: the standard's break points, round trips, and one rule for
floats and arrays."""
import numpy as np

from sketch2scene.geometry.srgb import linear_to_srgb, srgb_to_linear


def test_round_trip_and_known_values():
    v = np.linspace(0, 1, 257)
    np.testing.assert_allclose(linear_to_srgb(srgb_to_linear(v)), v, atol=1e-12)
    assert abs(srgb_to_linear(0.5) - 0.21404114) < 1e-8  # IEC 61966-2-1
    assert srgb_to_linear(0.04045) == 0.04045 / 12.92
    assert abs(linear_to_srgb(2.0) - 1.0) < 1e-15 and linear_to_srgb(-1.0) == 0.0  # clipped


def test_floats_and_arrays_agree_and_arrays_keep_their_type():
    v = np.linspace(0, 1, 33)
    assert [srgb_to_linear(float(x)) for x in v] == list(srgb_to_linear(v))
    assert np.allclose([linear_to_srgb(float(x)) for x in v], linear_to_srgb(v), rtol=0, atol=1e-15)
    assert srgb_to_linear(v.astype(np.float32)).dtype == np.float32
    assert linear_to_srgb(v.astype(np.float32)).dtype == np.float32
    assert isinstance(srgb_to_linear(0.3), float)
