"""North-up map previews of a bundle model: shaded heightmap, splat composite with
a legend, placements (water, footprints, trees) over the shading."""
from __future__ import annotations

import numpy as np

from ...bundle.model import Bundle
from ...defaults import (PREVIEW_BRIDGE_SRGB as BRIDGE_SRGB, PREVIEW_ELEVATION_GAIN_SRGB, PREVIEW_ELEVATION_LOW_SRGB,
                         PREVIEW_FOOTPRINT_ALPHA, PREVIEW_FOOTPRINT_SRGB as FOOTPRINT_SRGB, PREVIEW_HEIGHTMAP_SHADING,
                         PREVIEW_HEIGHTMAP_WATER_ALPHA, PREVIEW_HILLSHADE_LIGHT, PREVIEW_LAYER_FALLBACK_SRGB, PREVIEW_PLACEMENTS_SHADING,
                         PREVIEW_PLACEMENTS_WATER_ALPHA, PREVIEW_PX, PREVIEW_SPLAT_SHADING, PREVIEW_TREE_CROWN_M,
                         PREVIEW_TREE_MIN_RADIUS_PX, PREVIEW_TREE_SRGB, PREVIEW_WATER_SRGB as WATER_SRGB)
from ...geometry.heightgrid import heightfield_normals
from ...geometry.polygon import polygon_cover, polygon_mask


def _resample(a: np.ndarray, n: int) -> np.ndarray:
    idx = np.minimum((np.arange(n) + 0.5) * a.shape[0] / n, a.shape[0] - 1).astype(int)
    return a[idx][:, idx]


def hillshade(heights_m: np.ndarray, cell_m: float) -> np.ndarray:
    """Lambert shading of a height grid, light from the north-west, 45 degrees up.

    Parameters
    ----------
    heights_m : (R, R) float
        Heights in meters, row 0 = south, column 0 = west.
    cell_m : float
        Vertex spacing along both axes, meters.

    Returns
    -------
    (R, R) float64
        Shading in 0..1, the rows in the order of heights_m.
    """
    n = heightfield_normals(heights_m, cell_m, cell_m)
    light = np.array(PREVIEW_HILLSHADE_LIGHT)
    return np.clip(n @ (light / np.linalg.norm(light)), 0.0, 1.0)


def _shade(bundle: Bundle, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(hillshade, elevation 0..1), both (n, n) north up."""
    t = bundle.terrain
    h = t.heights_m(_resample(t.heights, n))  # row 0 = south; converted after the resampling
    shade = hillshade(h, t.size_m[0] / n)[::-1]
    elev = ((h - h.min()) / max(float(np.ptp(h)), 1e-9))[::-1]
    return shade, elev


def _to_u8(img: np.ndarray) -> np.ndarray:
    return np.rint(np.clip(img, 0, 1) * 255).astype(np.uint8)


def _world_to_px(bundle: Bundle, x, z, n):
    t = bundle.terrain
    col = (np.asarray(x) - t.position_m[0]) / t.size_m[0] * n
    row = n - (np.asarray(z) - t.position_m[2]) / t.size_m[2] * n  # north up
    return row, col


def heightmap_preview(bundle: Bundle, n: int = PREVIEW_PX) -> np.ndarray:
    """Hillshaded elevation ramp, water tinted.

    Parameters
    ----------
    bundle : Bundle
    n : int
        The picture's side, pixels.

    Returns
    -------
    (n, n, 3) uint8
        sRGB, north up (row 0 = the terrain's north edge).
    """
    shade, elev = _shade(bundle, n)
    (lo_r, lo_g, lo_b), (gain_r, gain_g, gain_b) = PREVIEW_ELEVATION_LOW_SRGB, PREVIEW_ELEVATION_GAIN_SRGB
    ramp = np.stack([lo_r + gain_r * elev, lo_g + gain_g * elev, lo_b + gain_b * elev], axis=-1)
    ambient, direct = PREVIEW_HEIGHTMAP_SHADING
    img = ramp * (ambient + direct * shade[..., None])
    _fill_water(bundle, img, alpha=PREVIEW_HEIGHTMAP_WATER_ALPHA)
    return _to_u8(img)


def _fill_water(bundle: Bundle, img: np.ndarray, alpha: float) -> None:
    """Tint the pixels whose centers lie in a water outline (each pixel once)."""
    n = img.shape[0]
    water = np.zeros(img.shape[:2], bool)
    for w in bundle.water:
        pts = np.asarray(w.outline_m)
        rr, cc = _world_to_px(bundle, pts[:, 0], pts[:, 1], n)
        water |= polygon_cover(rr, cc, img.shape[:2])  # a scanline fill: lake outlines have thousands of vertices
    img[water] = img[water] * (1 - alpha) + np.array(WATER_SRGB) * alpha


def splat_preview(bundle: Bundle, n: int = PREVIEW_PX) -> np.ndarray:
    """Layer colors blended by splat weight and shaded, with a legend strip below.

    Parameters
    ----------
    bundle : Bundle
    n : int
        The map's side, pixels.

    Returns
    -------
    (n + legend, n, 3) uint8
        sRGB, the map north up; the legend is 18 pixels a row of layers (n // 128
        layers a row, at least 1) plus 6.
    """
    from PIL import Image, ImageDraw

    t = bundle.terrain
    shade, _ = _shade(bundle, n)
    colors = np.array([layer.mean_color_srgb or PREVIEW_LAYER_FALLBACK_SRGB for layer in t.layers])
    img = (_resample(t.splat, n)[::-1].astype(np.float64) / 255.0) @ colors
    ambient, direct = PREVIEW_SPLAT_SHADING
    img = img * (ambient + direct * shade[..., None])
    row_h = 18
    per_row = max(1, n // 128)
    rows = -(-len(t.layers) // per_row)
    legend = Image.new("RGB", (n, rows * row_h + 6), (255, 255, 255))
    draw = ImageDraw.Draw(legend)
    for k, layer in enumerate(t.layers):
        x, y = (k % per_row) * (n // per_row) + 4, (k // per_row) * row_h + 4
        draw.rectangle([x, y, x + 12, y + 12], fill=tuple(int(c * 255) for c in colors[k]), outline=(0, 0, 0))
        draw.text((x + 17, y), layer.category, fill=(0, 0, 0))
    return np.concatenate([_to_u8(img), np.asarray(legend)], axis=0)


def placements_preview(bundle: Bundle, n: int = PREVIEW_PX) -> np.ndarray:
    """Water, prefab footprints (bridges orange) and tree crowns over a gray hillshade.

    Parameters
    ----------
    bundle : Bundle
    n : int
        The picture's side, pixels.

    Returns
    -------
    (n, n, 3) uint8
        sRGB, north up.
    """
    from skimage.draw import disk, line

    shade, _ = _shade(bundle, n)
    ambient, direct = PREVIEW_PLACEMENTS_SHADING
    img = np.repeat((ambient + direct * shade)[..., None], 3, axis=-1)
    _fill_water(bundle, img, alpha=PREVIEW_PLACEMENTS_WATER_ALPHA)
    for p in bundle.prefabs:
        if len(p.footprint_m) >= 3:
            pts = np.asarray(p.footprint_m)
            rr, cc = _world_to_px(bundle, pts[:, 0], pts[:, 1], n)
            color = BRIDGE_SRGB if p.category == "bridge" else FOOTPRINT_SRGB
            inside = polygon_mask(rr, cc, img.shape[:2])
            img[inside] = img[inside] * (1 - PREVIEW_FOOTPRINT_ALPHA) + np.array(color) * PREVIEW_FOOTPRINT_ALPHA
            for k in range(len(rr)):  # outline (skimage's polygon_perimeter needs matplotlib)
                lr, lc = line(int(rr[k]), int(cc[k]), int(rr[(k + 1) % len(rr)]), int(cc[(k + 1) % len(rr)]))
                keep = (lr >= 0) & (lr < n) & (lc >= 0) & (lc < n)
                img[lr[keep], lc[keep]] = color
    cell_px = n / bundle.terrain.size_m[0]
    crown = {proto.id: bundle.crown_radius_m(proto.id) for proto in bundle.tree_prototypes}
    for tr in bundle.trees:
        r, c = _world_to_px(bundle, tr.position_m[0], tr.position_m[2], n)
        radius = max(PREVIEW_TREE_MIN_RADIUS_PX, crown.get(tr.prototype, PREVIEW_TREE_CROWN_M) * tr.width_scale * cell_px)
        fr, fc = disk((float(r), float(c)), radius, shape=img.shape[:2])
        img[fr, fc] = PREVIEW_TREE_SRGB
    return _to_u8(img)
