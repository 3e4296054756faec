"""Binary codecs of the bundle: RAW16 heightmaps, RGBA splatmaps, 8-bit maps, PNG.

Pure functions over bytes and arrays; only writers and readers call them on files.
"""
from __future__ import annotations

import io

import numpy as np
from PIL import Image

# Decompression-bomb guard: no bundle image is larger than 4097 x 4097.
MAX_IMAGE_PIXELS = 4097 * 4097


def quantize_heights(heights_m: np.ndarray, base_y_m: float, size_y_m: float) -> np.ndarray:
    """World heights (R, R) in meters -> uint16 codes with y = base + v/65535*size."""
    if size_y_m <= 0:
        return np.zeros(heights_m.shape, dtype=np.uint16)
    v = np.rint((np.asarray(heights_m, dtype=np.float64) - base_y_m) / size_y_m * 65535.0)
    return np.clip(v, 0, 65535).astype(np.uint16)


def encode_r16(heights: np.ndarray) -> bytes:
    """uint16 (R, R), row 0 = south -> little-endian RAW, row-major, row 0 first."""
    return np.ascontiguousarray(heights, dtype="<u2").tobytes()


def decode_r16(data: bytes, resolution: int) -> np.ndarray:
    """Little-endian RAW16 bytes -> uint16 (R, R); raises ValueError on a size mismatch."""
    expected = resolution * resolution * 2
    if len(data) != expected:
        raise ValueError(f"RAW16 has {len(data)} bytes, expected {expected}")
    return np.frombuffer(data, dtype="<u2").reshape(resolution, resolution).astype(np.uint16)


def quantize_weights(weights: np.ndarray, total: int = 255) -> np.ndarray:
    """Float weights (..., L) >= 0 -> uint8 summing to exactly `total` per texel.

    Largest-remainder rounding: floor every share, then give the missing units to the
    largest remainders (ties to the lower layer index, so the result is deterministic).
    A texel with no weight at all goes to layer 0.
    """
    w = np.clip(np.asarray(weights, dtype=np.float64), 0.0, None)
    s = w.sum(axis=-1, keepdims=True)
    empty = s[..., 0] <= 0
    w = np.where(s > 0, w / np.where(s > 0, s, 1.0), 0.0)
    w[empty, 0] = 1.0
    scaled = w * total
    base = np.floor(scaled)
    missing = np.rint(total - base.sum(axis=-1)).astype(np.int64)
    remainder = scaled - base
    # Hand out the missing units one at a time to the largest remainder; argmax takes
    # the lowest index on ties, so the result is deterministic. At most L passes.
    flat_base = base.reshape(-1, w.shape[-1])
    flat_rem = remainder.reshape(-1, w.shape[-1])
    flat_missing = missing.reshape(-1)
    rows = np.arange(flat_base.shape[0])
    for _ in range(w.shape[-1]):
        need = flat_missing > 0
        if not need.any():
            break
        k = np.argmax(flat_rem, axis=1)
        flat_base[rows[need], k[need]] += 1
        flat_rem[rows[need], k[need]] = -1.0
        flat_missing -= need
    return base.astype(np.uint8)


def png_bytes(image: np.ndarray, mode: str) -> bytes:
    """Deterministic PNG (no time or text chunks) of a uint8/uint16 array."""
    buf = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(image), mode=None).convert(mode).save(
        buf, format="PNG", optimize=False, compress_level=6
    )
    return buf.getvalue()


def encode_splatmaps(splat: np.ndarray) -> list[bytes]:
    """uint8 (A, A, L), row 0 = south -> ceil(L/4) RGBA PNGs with the top row = north."""
    a, _, layers = splat.shape
    out = []
    for k in range(0, layers, 4):
        rgba = np.zeros((a, a, 4), dtype=np.uint8)
        chunk = splat[:, :, k : k + 4]
        rgba[:, :, : chunk.shape[2]] = chunk
        out.append(png_bytes(rgba[::-1], "RGBA"))
    return out


def open_png(data: bytes) -> Image.Image:
    """Open PNG bytes with the size checked before the pixels are decoded."""
    image = Image.open(io.BytesIO(data))
    if image.format != "PNG":
        raise ValueError(f"not a PNG but {image.format}")
    w, h = image.size
    if w * h > MAX_IMAGE_PIXELS:
        raise ValueError(f"image of {w}x{h} pixels exceeds the {MAX_IMAGE_PIXELS}-pixel limit")
    return image


def decode_splatmap(data: bytes) -> np.ndarray:
    """One RGBA PNG -> uint8 (A, A, 4), row 0 = south. Raises ValueError if not RGBA8."""
    image = open_png(data)
    if image.mode != "RGBA":
        raise ValueError(f"splatmap mode is {image.mode}, expected RGBA")
    return np.asarray(image, dtype=np.uint8)[::-1].copy()


def encode_gray8(values: np.ndarray) -> bytes:
    """uint8 (D, D), row 0 = south -> 8-bit grayscale PNG with the top row = north."""
    return png_bytes(np.asarray(values, dtype=np.uint8)[::-1], "L")


def decode_gray8(data: bytes) -> np.ndarray:
    image = open_png(data)
    if image.mode != "L":
        raise ValueError(f"mode is {image.mode}, expected L (8-bit gray)")
    return np.asarray(image, dtype=np.uint8)[::-1].copy()
