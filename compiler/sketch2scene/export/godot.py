"""Bundle model -> the maps Godot's Terrain3D addon imports (written by
`sketch2scene export-gltf --terrain3d DIR`), aligned with the glTF scene.

Terrain3D stores one uniform vertex spacing, so the heights are resampled to a grid
of spacing size.x / (R - 1) on both axes. In Godot (right-handed, Y up; the glTF
scene's frame: x_godot = -x_unity) pixel (column i, row j) lies at
X = origin.x + i * spacing, Z = origin.z + j * spacing: row 0 is the south edge,
column 0 the east edge. Files:

    height.exr       one FLOAT channel R, heights in meters (position.y included)
    height.png       the same as 16-bit grayscale, y = height_min + v / 65535 * range
    control.exr      Terrain3D's control map: uint32 bit fields in a FLOAT channel R
                     (base texture id << 27 | overlay id << 22 | blend << 14)
    color.png        the baked splat albedo at the map's size (Terrain3D color map)
    splat_K.png      the bundle's splat weights resampled (RGBA, 4 layers each)
    terrain3d.json   spacing, origin, size, layer -> texture id, the import steps' numbers
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..bundle.codecs import encode_exr32f, png_bytes, quantize_weights
from ..bundle.model import Bundle
from ..defaults import BAKE_MIN_PX, TERRAIN3D_COLOR_MAX_PX
from .common import check_folder_output, replace_folder, resample, resample_blocks
from .usd import bake_albedo

MARKER = "terrain3d.json"
WHAT = "Terrain3D export"
MAX_SIDE_PX = 16384  # Terrain3D's world is 16k x 16k vertices at most


def control_bits(weights: np.ndarray) -> np.ndarray:
    """Terrain3D control values of splat weights: the two strongest layers as base and overlay.

    Ties go to the lower index as the base; blend = overlay / (base + overlay) * 255.
    Layers beyond 32 cannot be ids (<= 31).

    Parameters
    ----------
    weights : (H, W, L) uint8
        Splat weights per layer.

    Returns
    -------
    (H, W) uint32
        base id << 27 | overlay id << 22 | blend << 14.
    """
    w = weights.astype(np.int64)
    order = np.argsort(-w, axis=-1, kind="stable")
    base, over = order[..., 0], order[..., 1] if w.shape[-1] > 1 else order[..., 0]
    wb = np.take_along_axis(w, base[..., None], -1)[..., 0]
    wo = np.take_along_axis(w, over[..., None], -1)[..., 0] if w.shape[-1] > 1 else np.zeros_like(wb)
    blend = np.where(wb + wo > 0, np.rint(255.0 * wo / np.maximum(wb + wo, 1)), 0).astype(np.int64)
    bits = (np.minimum(base, 31) << 27) | (np.minimum(over, 31) << 22) | (blend << 14)
    return bits.astype(np.uint32)


def export_terrain3d(bundle: Bundle, out_dir) -> dict:
    """Write the Terrain3D maps of the module docstring into the folder `out_dir`,
    atomically; returns terrain3d.json's document (spacing, origin, size in pixels,
    layer -> texture id)."""
    check_folder_output(Path(out_dir), WHAT)
    t = bundle.terrain
    x0, y0, z0 = t.position_m
    sx, sy, sz = t.size_m
    r = t.heightmap_resolution
    spacing = sx / (r - 1)
    nx = r
    nz = int(round(sz / spacing)) + 1
    if max(nx, nz) > MAX_SIDE_PX:
        from ..errors import fail

        raise fail("S2S-E141", "terrain too large for Terrain3D's 16k world", actual=[nx, nz], expected=f"<= {MAX_SIDE_PX}")
    # Rows over z at the uniform spacing (the last row may stop short of the north edge
    # by under half a spacing), columns over x; then columns flipped (Godot X = -x).
    zr = np.minimum(np.arange(nz) * spacing, sz) / sz * (r - 1)
    codes = np.empty((nz, nx))
    for r0, blk in resample_blocks(t.heights, nz, nx, "corners", row_pos=zr):
        codes[r0 : r0 + len(blk)] = blk[:, ::-1]
    heights = y0 + codes / 65535.0 * sy
    # encode_exr32f puts its first row last (north up): rows go in north first so that
    # the file's first row is the south edge, as Terrain3D's row 0 (smallest Z).
    files = {"height.exr": encode_exr32f(heights[::-1].astype(np.float32)),
             "height.png": png_bytes(np.ascontiguousarray(np.rint(codes).astype(np.uint16)), "I;16")}
    # Vertices over the splat's texels (row positions as the heights', in texels).
    a = t.alphamap_resolution
    weights = np.empty((nz, nx, len(t.layers)), np.uint8)
    for r0, blk in resample_blocks(t.splat, nz, nx, "vertices_on_texels", row_pos=zr / (r - 1) * a - 0.5):
        weights[r0 : r0 + len(blk)] = quantize_weights(blk[:, ::-1])
    files["control.exr"] = encode_exr32f(control_bits(weights).view(np.float32)[::-1])
    for k in range(0, len(t.layers), 4):
        rgba = np.zeros((nz, nx, 4), np.uint8)
        rgba[..., : min(4, len(t.layers) - k)] = weights[..., k : k + 4]
        files[f"splat_{k // 4}.png"] = png_bytes(np.ascontiguousarray(rgba), "RGBA")
    albedo = bake_albedo(bundle, max(BAKE_MIN_PX, min(TERRAIN3D_COLOR_MAX_PX, max(nx, nz))))[::-1]  # rows south first
    files["color.png"] = png_bytes(np.ascontiguousarray(resample(albedo, nz, nx, "centers")[:, ::-1].round().clip(0, 255).astype(np.uint8)), "RGB")
    doc = {
        "format": "sketch2scene.terrain3d/1",
        "size_px": [nx, nz],
        "vertex_spacing_m": spacing,
        "origin_m": [-(x0 + sx), 0.0, z0],
        "center_m": [-(x0 + sx) + (nx - 1) * spacing / 2, 0.0, z0 + (nz - 1) * spacing / 2],
        "height_m": {"min": float(heights.min()), "max": float(heights.max()), "png16_base": y0, "png16_range": sy},
        "layers": [{"texture_id": k, "name": l.name, "category": l.category, "albedo_tile_m": list(l.tile_size_m)}
                   for k, l in enumerate(t.layers)],
        "frame": "Godot X = -x, Z = z of the bundle (the glTF scene's frame); pixel column i -> X, row j -> Z; "
                 "row 0 = south edge, column 0 = east edge",
    }
    files[MARKER] = (json.dumps(doc, indent=2, sort_keys=True) + "\n").encode()
    replace_folder(files, out_dir, WHAT)
    return doc

