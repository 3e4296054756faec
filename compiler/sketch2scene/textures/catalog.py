"""Texture libraries: the built-in procedural one and users' catalogs on disk.

A catalog JSON (`--textures CATALOG.json`):
    {"format": "sketch2scene.textures/1",
     "tiles": [{"id": "grass_a", "category": "grass", "albedo": "grass_a.png",
                "normal": "grass_a_n.png", "tile_size_m": 6.0, "smoothness": 0.1}]}
Paths are relative to the catalog file and must stay inside its folder.
"""
from __future__ import annotations

import hashlib
import io
import os
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Callable

import numpy as np
from PIL import Image

from .. import jsonio
from ..bundle.codecs import png_bytes
from ..defaults import TEXTURE_DEFAULT_SMOOTHNESS, TEXTURE_MEAN_DEFAULT_PX, TEXTURE_MEAN_USER_PX
from ..errors import Problem, S2SError, fail
from .procedural import DEFAULT_STYLES, generate_tile


@dataclass(frozen=True)
class TextureTile:
    """A texture tile of a library: its category, world size (m), smoothness, mean
    color (sRGB 0..1), and a loader of its albedo and normal PNGs."""

    id: str
    category: str
    tile_size_m: float
    smoothness: float
    mean_color_srgb: tuple[float, float, float]
    load: Callable[[], tuple[bytes, bytes | None]]  # -> (albedo PNG, normal PNG or None)


def _cache_dir() -> Path | None:
    """Where generated default tiles are kept between runs (generating one is not free)."""
    base = os.environ.get("SKETCH2SCENE_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "sketch2scene")
    return Path(base) / f"tiles-{_LIBRARY_VERSION}"


_LIBRARY_VERSION = "1"


@lru_cache(maxsize=None)
def _default_png(index: int) -> tuple[bytes, bytes]:
    style = DEFAULT_STYLES[index]
    key = hashlib.sha256(repr(style).encode()).hexdigest()[:16]
    cache = _cache_dir()
    paths = (cache / f"{key}_albedo.png", cache / f"{key}_normal.png")
    try:
        return paths[0].read_bytes(), paths[1].read_bytes()
    except OSError:
        pass
    albedo, normal = generate_tile(style)
    out = png_bytes(albedo, "RGB"), png_bytes(normal, "RGB")
    try:  # best effort: a read-only home only costs time
        cache.mkdir(parents=True, exist_ok=True)
        for path, data in zip(paths, out):
            tmp = path.with_suffix(f".{os.getpid()}.tmp")
            tmp.write_bytes(data)
            os.replace(tmp, path)
    except OSError:
        pass
    return out


@lru_cache(maxsize=None)
def _default_mean(index: int) -> tuple[float, float, float]:
    albedo, _ = generate_tile(DEFAULT_STYLES[index], size_px=TEXTURE_MEAN_DEFAULT_PX)
    return tuple(float(v) for v in albedo.reshape(-1, 3).mean(axis=0) / 255.0)


def default_library() -> list[TextureTile]:
    """The built-in procedural tiles (textures.procedural), one per style variant."""
    return [
        TextureTile(
            id=f"{s.category}_{s.variant}",
            category=s.category,
            tile_size_m=s.tile_size_m,
            smoothness=s.smoothness,
            mean_color_srgb=_default_mean(i),
            load=lambda i=i: _default_png(i),
        )
        for i, s in enumerate(DEFAULT_STYLES)
    ]


def load_catalog(path: Path) -> list[TextureTile]:
    """Read a user catalog (schemas/texture-catalog.schema.json); every problem
    raises S2S-E112 naming the file, the field's JSON pointer and the value."""
    name = str(path)
    items, root = jsonio.read_catalog(Path(path), schema_name="texture-catalog.schema.json", items="tiles",
                                      code="S2S-E112", what="texture catalog")
    tiles = []
    for k, t in enumerate(items):
        ptr = f"/tiles/{k}"

        def resolve(rel: str, field: str) -> Path:
            try:
                p = (root / rel).resolve()
                inside, exists = p.is_relative_to(root), p.is_file()
            except OSError:
                inside, exists = True, False
            if not inside:
                raise fail("S2S-E112", "texture path leaves the catalog folder", file=name, pointer=f"{ptr}/{field}", actual=rel)
            if not exists:
                raise fail("S2S-E112", "texture file does not exist", file=name, pointer=f"{ptr}/{field}", actual=rel)
            return p

        albedo = resolve(t["albedo"], "albedo")
        normal = resolve(t["normal"], "normal") if "normal" in t else None
        try:
            with Image.open(albedo) as im:
                rgb = np.asarray(im.convert("RGB").resize((TEXTURE_MEAN_USER_PX, TEXTURE_MEAN_USER_PX)), dtype=np.float64)
        except Exception as exc:
            raise fail("S2S-E112", f"albedo is not a readable image: {exc}", file=str(albedo)) from None
        mean = tuple(float(v) for v in rgb.reshape(-1, 3).mean(axis=0) / 255.0)
        tiles.append(TextureTile(t["id"], t["category"], float(t["tile_size_m"]), float(t.get("smoothness", TEXTURE_DEFAULT_SMOOTHNESS)), mean,
                                 load=lambda a=albedo, n=normal: (_as_png(a), _as_png(n) if n else None)))
    return tiles


MAX_TEXTURE_BYTES = 256 * 1024**2


def _as_png(path: Path) -> bytes:
    """The file as PNG bytes (re-encoded deterministically when it is not a PNG)."""
    data = jsonio.read_regular(path, limit=MAX_TEXTURE_BYTES, what="texture", too_large_code="S2S-E112")
    if data[:8] == b"\x89PNG\r\n\x1a\n":
        return data
    with Image.open(io.BytesIO(data)) as im:
        return png_bytes(np.asarray(im.convert("RGB")), "RGB")


def srgb_to_lab(rgb: np.ndarray) -> np.ndarray:
    """CIELAB of sRGB colors (scikit-image's D65 conversion).

    Parameters
    ----------
    rgb : (..., 3) array_like of float
        sRGB in 0..1.

    Returns
    -------
    (N, 3) float64
        L (0..100), a, b of the N = rgb.size / 3 colors, flattened in order.
    """
    from skimage.color import rgb2lab

    return rgb2lab(np.asarray(rgb, dtype=np.float64).reshape(-1, 1, 3)).reshape(-1, 3)


def pick_tile(tiles: list[TextureTile], category: str, target_srgb: tuple[float, float, float] | None) -> TextureTile:
    """The tile of `category` whose mean color is nearest (CIELAB) to the target color.

    Without a target (no pixels of that class), the category's first tile."""
    candidates = [t for t in tiles if t.category == category]
    if not candidates:
        raise S2SError(Problem("S2S-E112", f"the texture library has no tile of category {category!r}",
                               expected=sorted({t.category for t in tiles})))
    if target_srgb is None:
        return candidates[0]
    lab = srgb_to_lab(np.array([c.mean_color_srgb for c in candidates]))
    target = srgb_to_lab(np.array([target_srgb]))[0]
    return candidates[int(np.argmin(np.linalg.norm(lab - target, axis=1)))]
