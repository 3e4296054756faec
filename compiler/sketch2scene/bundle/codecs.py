"""Binary codecs of the bundle: RAW16 heightmaps, RGBA splatmaps, 8-bit maps, PNG.

Pure functions over bytes and arrays; only writers and readers call them on files.
"""
from __future__ import annotations

import io
import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np
from numba import njit, prange
from PIL import Image

from ..jit import parallel_kernel

# Decompression-bomb guard: no bundle image is larger than 4097 x 4097.
MAX_IMAGE_PIXELS = 4097 * 4097


def quantize_heights(heights_m: np.ndarray, base_y_m: float, size_y_m: float) -> np.ndarray:
    """World heights -> uint16 codes with y = base + v / 65535 * size (rounded to nearest, clipped to 0..65535).

    Parameters
    ----------
    heights_m : (R, R) array_like of float
        Heights y in meters.
    base_y_m : float
        The height of code 0, meters (the terrain's position.y).
    size_y_m : float
        The height of code 65535 above base, meters; <= 0 gives all zeros.

    Returns
    -------
    (R, R) uint16
    """
    if size_y_m <= 0:
        return np.zeros(heights_m.shape, dtype=np.uint16)
    v = np.rint((np.asarray(heights_m, dtype=np.float64) - base_y_m) / size_y_m * 65535.0)
    return np.clip(v, 0, 65535).astype(np.uint16)


def encode_r16(heights: np.ndarray) -> bytes:
    """The heightmap as little-endian RAW16, row-major, row 0 first.

    Parameters
    ----------
    heights : (R, R) uint16
        Codes, row 0 = south.

    Returns
    -------
    bytes
        2 R^2 bytes.
    """
    return np.ascontiguousarray(heights, dtype="<u2").tobytes()


def decode_r16(data: bytes, resolution: int) -> np.ndarray:
    """Little-endian RAW16 bytes -> heightmap codes; ValueError on a size mismatch.

    Parameters
    ----------
    data : bytes
        2 R^2 bytes, row-major, row 0 first.
    resolution : int
        R.

    Returns
    -------
    (R, R) uint16
        Codes, row 0 = south.
    """
    expected = resolution * resolution * 2
    if len(data) != expected:
        raise ValueError(f"RAW16 has {len(data)} bytes, expected {expected}")
    return np.frombuffer(data, dtype="<u2").reshape(resolution, resolution).astype(np.uint16)


def heights_f32(heights: np.ndarray, base_y_m: float, size_y_m: float) -> np.ndarray:
    """Heightmap codes -> world heights, computed in float64 and rounded once: what the EXR copy stores.

    Parameters
    ----------
    heights : (R, R) uint16
        Codes.
    base_y_m, size_y_m : float
        The terrain's position.y and size.y, meters.

    Returns
    -------
    (R, R) float32
        Heights y in meters, base + code / 65535 * size.
    """
    return (base_y_m + heights.astype(np.float64) / 65535.0 * size_y_m).astype(np.float32)


def encode_png16(heights: np.ndarray) -> bytes:
    """Heightmap codes as a 16-bit grayscale PNG, top row = north (what image tools, Unreal and
    Terrain3D show as north up).

    Parameters
    ----------
    heights : (R, R) array_like of uint16
        Codes, row 0 = south.

    Returns
    -------
    bytes
        PNG (mode I;16).
    """
    return png_bytes(np.ascontiguousarray(np.asarray(heights, dtype=np.uint16)[::-1]), "I;16")


def decode_png16(data: bytes) -> np.ndarray:
    """16-bit grayscale PNG -> heightmap codes; ValueError if it is not 16-bit gray without transparency.

    Parameters
    ----------
    data : bytes
        PNG, top row = north.

    Returns
    -------
    (H, W) uint16
        Codes, row 0 = south.
    """
    image = open_png(data)
    if image.mode not in ("I;16", "I;16B") or image.info.get("transparency") is not None:
        raise ValueError(f"mode is {image.mode}, expected 16-bit grayscale (I;16)")
    return np.asarray(image, dtype=np.uint16)[::-1].copy()


EXR_CHANNEL = "R"  # a lone R: Godot loads it as FORMAT_RF (Terrain3D's height format)


def encode_exr32f(heights_m: np.ndarray) -> bytes:
    """World heights as a single-channel (R) 32-bit float scanline EXR, ZIP compressed, top row = north.

    Parameters
    ----------
    heights_m : (R, R) array_like of float
        Heights y in meters, row 0 = south; stored as float32.

    Returns
    -------
    bytes
        The EXR file.
    """
    import tempfile

    import OpenEXR

    pixels = np.ascontiguousarray(np.asarray(heights_m, dtype=np.float32)[::-1])
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "h.exr")
        with OpenEXR.File(header, {EXR_CHANNEL: pixels}) as f:
            f.write(path)
        with open(path, "rb") as fh:
            return fh.read()


def exr_header_size(data: bytes) -> tuple[int, int, list[str]]:
    """(width, height, channel names) of an EXR, from its header
    only (before any pixel is decoded). ValueError when it does not open."""
    import tempfile

    import OpenEXR

    if data[:4] != b"\x76\x2f\x31\x01":
        raise ValueError("not an OpenEXR file (bad magic number)")
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "h.exr")
        with open(path, "wb") as fh:
            fh.write(data)
        try:
            with OpenEXR.File(path, header_only=True) as f:
                (x0, y0), (x1, y1) = f.header()["dataWindow"]
                names = [c.name for c in f.header()["channels"]]
        except Exception as exc:  # OpenEXR raises RuntimeError, KeyError... on corrupt data
            raise ValueError(f"EXR header does not parse: {exc}") from exc
    return int(x1 - x0 + 1), int(y1 - y0 + 1), names


def decode_exr32f(data: bytes) -> np.ndarray:
    """Single-channel (R) 32-bit float EXR -> world heights; ValueError when it does not decode or is not float32.

    Parameters
    ----------
    data : bytes
        The EXR file, top row = north.

    Returns
    -------
    (H, W) float32
        Heights y in meters, row 0 = south.
    """
    import tempfile

    import OpenEXR

    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "h.exr")
        with open(path, "wb") as fh:
            fh.write(data)
        try:
            with OpenEXR.File(path) as f:
                pixels = f.channels()[EXR_CHANNEL].pixels
        except Exception as exc:
            raise ValueError(f"EXR pixel data does not decode: {exc}") from exc
    if pixels.dtype != np.float32 or pixels.ndim != 2:
        raise ValueError(f"EXR channel {EXR_CHANNEL} is {pixels.dtype} {pixels.shape}, expected float32 (H, W)")
    return pixels[::-1].copy()


def quantize_weights(weights: np.ndarray, total: int = 255) -> np.ndarray:
    """Float weights -> uint8 weights summing to exactly `total` per texel.

    Largest-remainder rounding: floor every share, then give the missing units to the
    largest remainders (ties to the lower layer index, so the result is deterministic).
    Negative weights count as 0; a texel with no weight at all goes to layer 0.

    Parameters
    ----------
    weights : (..., L) array_like of float
        Per texel, the L layers' weights (any scale).
    total : int
        The sum of every texel's weights, at most 255.

    Returns
    -------
    (..., L) uint8
        The shape of weights.
    """
    w = np.asarray(weights)
    flat = np.ascontiguousarray(w.reshape(-1, w.shape[-1]))
    out = np.empty(flat.shape, dtype=np.uint8)
    quantize_rows(flat, float(total), out)
    return out.reshape(w.shape)


@njit(inline="always")
def quantize_shares(w, layers, m, total, out, row):
    """The weights w[:m] (float64, clamped at 0 here; w is modified) of the layers
    layers[:m] (ascending) -> uint8 out[row, layers[q]] summing to exactly `total`,
    by largest remainder (ties to the lower layer index); no weight at all: all to
    layers[0]. Other entries of out[row] are not written: a caller that passes only
    a texel's non-zero layers has zeroed the rest (the result is the same as for all
    layers, since a zero weight has no remainder to win a unit with).
    (A row index, not a row view: a view per texel costs a reference-count update
    that parallel threads fight over.)"""
    s = 0.0
    top = 0
    for q in range(m):
        w[q] = max(w[q], 0.0)
        s += w[q]
        if w[q] > w[top]:
            top = q
    if s <= 0.0:
        w[0], s = 1.0, 1.0
    # One dominant layer (most texels): it gets everything, as the full rule would,
    # since the others then share less than half a unit.
    if w[top] / s * total > total - 0.5 + 1e-9:
        for q in range(m):
            out[row, layers[q]] = 0
        out[row, layers[top]] = np.uint8(total)
        return
    # np.floor, not math.floor: numba's math.floor returns an int (a conversion per call).
    rounded_sum = 0.0
    for q in range(m):
        w[q] = w[q] / s * total
        rounded_sum += np.floor(w[q] + 0.5)
    if rounded_sum == total:
        for q in range(m):
            out[row, layers[q]] = np.uint8(np.floor(w[q] + 0.5))
        return
    # Rounding half up does not sum to total: floor all, hand out the missing units.
    # out holds the floors and w the remainders from here (no scratch per texel).
    base_sum = 0.0
    for q in range(m):
        base = np.floor(w[q])
        out[row, layers[q]] = np.uint8(base)
        w[q] -= base
        base_sum += base
    missing = total - base_sum
    for q in range(m):
        rank = 0
        for p in range(m):
            if w[p] > w[q] or (w[p] == w[q] and p < q):
                rank += 1
        if rank < missing:
            out[row, layers[q]] += 1


@parallel_kernel
def quantize_rows(weights, total, out):
    """quantize_shares over every row of weights (N, L) float -> out uint8 (N, L)."""
    n, n_layers = weights.shape
    n_chunks = min(n, 256)
    all_layers = np.arange(n_layers)
    for chunk in prange(n_chunks):
        w = np.empty(n_layers, np.float64)
        for i in range(chunk * n // n_chunks, (chunk + 1) * n // n_chunks):
            for li in range(n_layers):
                w[li] = weights[i, li]
            quantize_shares(w, all_layers, n_layers, total, out, i)


def png_bytes(image: np.ndarray, mode: str, compress_level: int = 6) -> bytes:
    """Deterministic PNG (no time or text chunks) of an array.

    Parameters
    ----------
    image : (H, W) or (H, W, C) uint8 or uint16
        The pixels, top row first.
    mode : str
        The Pillow mode the PNG stores ("L", "RGB", "RGBA", "I;16").
    compress_level : int
        zlib level 0-9 (6: zlib's default balance of size and time).

    Returns
    -------
    bytes
    """
    buf = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(image), mode=None).convert(mode).save(
        buf, format="PNG", optimize=False, compress_level=compress_level
    )
    return buf.getvalue()


def encode_splatmaps(splat: np.ndarray) -> list[bytes]:
    """Splat weights as RGBA PNGs, four layers each, top row = north, encoded in parallel (Pillow's
    zlib runs without the GIL).

    Parameters
    ----------
    splat : (A, A, L) uint8
        Weights, row 0 = south.

    Returns
    -------
    list of bytes
        ceil(L / 4) PNGs; PNG k holds layers 4k .. 4k + 3 in R, G, B, A (zeros past
        the last layer).
    """
    a, _, layers = splat.shape

    def encode(k: int) -> bytes:
        rgba = np.zeros((a, a, 4), dtype=np.uint8)
        chunk = splat[:, :, k : k + 4]
        rgba[:, :, : chunk.shape[2]] = chunk
        return png_bytes(rgba[::-1], "RGBA")

    with ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
        return list(pool.map(encode, range(0, layers, 4)))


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
    """One RGBA splatmap PNG -> weights; ValueError if it is not RGBA8.

    Parameters
    ----------
    data : bytes
        PNG, top row = north.

    Returns
    -------
    (A, A, 4) uint8
        Weights of four layers, row 0 = south.
    """
    image = open_png(data)
    if image.mode != "RGBA":
        raise ValueError(f"splatmap mode is {image.mode}, expected RGBA")
    return np.asarray(image, dtype=np.uint8)[::-1].copy()


def encode_gray8(values: np.ndarray) -> bytes:
    """An 8-bit map as a grayscale PNG, top row = north.

    Parameters
    ----------
    values : (D, D) array_like of uint8
        Row 0 = south.

    Returns
    -------
    bytes
        PNG (mode L).
    """
    return png_bytes(np.asarray(values, dtype=np.uint8)[::-1], "L")


def decode_gray8(data: bytes) -> np.ndarray:
    """An 8-bit gray PNG stored north up -> its values; ValueError on another mode.

    Parameters
    ----------
    data : bytes
        PNG (mode L).

    Returns
    -------
    (H, W) uint8
        Row 0 = south.
    """
    image = open_png(data)
    if image.mode != "L":
        raise ValueError(f"mode is {image.mode}, expected L (8-bit gray)")
    return np.asarray(image, dtype=np.uint8)[::-1].copy()
