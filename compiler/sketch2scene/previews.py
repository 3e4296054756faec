"""Preview pictures of a bundle model: shaded heightmap with water, splat colors,
placements. North is up in every picture. Reads only the bundle model."""
from __future__ import annotations

import numpy as np

from .bundle.codecs import png_bytes
from .bundle.model import Bundle
from .terrain.grid import terrain_normals

PREVIEW_PX = 512


def _resample(a: np.ndarray, n: int) -> np.ndarray:
    idx = np.minimum((np.arange(n) + 0.5) * a.shape[0] / n, a.shape[0] - 1).astype(int)
    return a[idx][:, idx]


def hillshade(heights_m: np.ndarray, cell_m: float) -> np.ndarray:
    """Lambert shading (R, R) in 0..1, light from the north-west, 45 degrees up."""
    n = terrain_normals(heights_m, cell_m, cell_m)
    light = np.array([-1.0, 1.4, 1.0])
    return np.clip(n @ (light / np.linalg.norm(light)), 0.0, 1.0)


def _world_to_px(bundle: Bundle, x, z, n):
    t = bundle.terrain
    col = (np.asarray(x) - t.position_m[0]) / t.size_m[0] * n
    row = n - (np.asarray(z) - t.position_m[2]) / t.size_m[2] * n  # north up
    return row, col


def previews(bundle: Bundle, size_px: int = PREVIEW_PX) -> dict[str, bytes]:
    """{bundle path: PNG bytes} of the heightmap and splat previews."""
    from skimage.draw import disk, line, polygon

    t = bundle.terrain
    h = _resample(t.heights_m(), size_px)  # row 0 = south
    cell = t.size_m[0] / size_px
    shade = hillshade(h, cell)[::-1]
    elev = ((h - h.min()) / max(float(np.ptp(h)), 1e-9))[::-1]
    ramp = np.stack([0.35 + 0.5 * elev, 0.45 + 0.35 * elev, 0.25 + 0.45 * elev], axis=-1)
    height_rgb = ramp * (0.35 + 0.65 * shade[..., None])
    colors = np.array([layer.mean_color_srgb or (0.5, 0.5, 0.5) for layer in t.layers])
    splat_rgb = (_resample(t.splat, size_px)[::-1].astype(np.float64) / 255.0) @ colors
    splat_rgb = splat_rgb * (0.55 + 0.45 * shade[..., None])
    out = {}
    for name, img in (("heightmap", height_rgb), ("splat", splat_rgb)):
        img = img.copy()
        for w in bundle.water:
            pts = np.asarray(w.outline_m)
            rr, cc = _world_to_px(bundle, pts[:, 0], pts[:, 1], size_px)
            fr, fc = polygon(rr, cc, img.shape[:2])
            img[fr, fc] = img[fr, fc] * 0.3 + np.array([0.15, 0.35, 0.6]) * 0.7
        for p in bundle.prefabs:
            if len(p.footprint_m) >= 3:
                pts = np.asarray(p.footprint_m)
                rr, cc = _world_to_px(bundle, pts[:, 0], pts[:, 1], size_px)
                for k in range(len(rr)):
                    lr, lc = line(int(rr[k]), int(cc[k]), int(rr[(k + 1) % len(rr)]), int(cc[(k + 1) % len(rr)]))
                    keep = (lr >= 0) & (lr < size_px) & (lc >= 0) & (lc < size_px)
                    img[lr[keep], lc[keep]] = (0.9, 0.2, 0.1)
        for tr in bundle.trees:
            r, c = _world_to_px(bundle, tr.position_m[0], tr.position_m[2], size_px)
            fr, fc = disk((float(r), float(c)), 3.0, shape=img.shape[:2])
            img[fr, fc] = (0.02, 0.18, 0.02)
            fr, fc = disk((float(r), float(c)), 1.5, shape=img.shape[:2])
            img[fr, fc] = (0.25, 0.6, 0.2)
        out[f"previews/{name}.png"] = png_bytes(np.rint(np.clip(img, 0, 1) * 255).astype(np.uint8), "RGB")
    return out
