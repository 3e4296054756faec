"""User asset libraries: a catalog JSON of .glb files.

    {"format": "sketch2scene.assets/1",
     "assets": [{"id": "cottage_a", "path": "cottage_a.glb", "category": "building",
                 "bounds": {"min": [-4, 0, -3], "max": [4, 6, 3]},
                 "tags": ["medieval"], "color": [0.8, 0.7, 0.6]}]}

Bounds are in the bundle's Unity frame (meters, +Y up, origin at the base).
Retrieval: same category, then the smallest mismatch of footprint aspect ratio,
height and color to the instance.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from .. import jsonio
from ..errors import fail
from .gltf_read import MAX_GLB_BYTES, glb_problem


@dataclass(frozen=True)
class AssetEntry:
    """One asset of a user's library: its .glb bytes, its category (lower case),
    its box (Unity frame, meters, origin at the base), its color (sRGB 0..1) and tags."""

    id: str
    category: str
    data: bytes
    bounds_min_m: tuple[float, float, float]
    bounds_max_m: tuple[float, float, float]
    color_srgb: tuple[float, float, float] | None = None
    tags: tuple[str, ...] = field(default_factory=tuple)


def load_asset_catalog(path: Path) -> list[AssetEntry]:
    """Read a user asset catalog (schemas/asset-catalog.schema.json) and each .glb
    it lists (inside the catalog's folder, checked like a bundle's assets); every
    problem raises S2S-E114 naming the file, the field's pointer and the value."""
    name = str(path)
    assets, root = jsonio.read_catalog(Path(path), schema_name="asset-catalog.schema.json", items="assets",
                                       code="S2S-E114", what="asset catalog")
    out = []
    for k, a in enumerate(assets):
        ptr = f"/assets/{k}"
        rel, aid, cat = a["path"], a["id"], a["category"]
        lo, hi = [float(v) for v in a["bounds"]["min"]], [float(v) for v in a["bounds"]["max"]]
        for axis, (l, h) in enumerate(zip(lo, hi)):
            if not h > l:
                raise fail("S2S-E114", "asset bounds need max > min on every axis", file=name,
                           pointer=f"{ptr}/bounds/max/{axis}", actual=h, expected=f"> {l}")
        try:
            file = (root / rel).resolve()
            ok = file.is_relative_to(root) and file.is_file()
        except OSError:
            ok = False
        if not ok:
            raise fail("S2S-E114", "asset file is missing or outside the catalog folder", file=name, pointer=f"{ptr}/path", actual=rel)
        try:
            blob = jsonio.read_regular(file, limit=MAX_GLB_BYTES, what="asset", too_large_code="S2S-E114")
        except OSError as exc:
            raise fail("S2S-E114", f"asset cannot be read: {exc.strerror or exc}", file=name, pointer=f"{ptr}/path", actual=rel) from None
        problem = glb_problem(blob, rel)
        if problem is not None:
            raise fail("S2S-E114", f"asset is not a valid .glb: {problem.message}", file=name, pointer=f"{ptr}/path", actual=rel)
        color = a.get("color")
        out.append(AssetEntry(aid, cat.lower(), blob, tuple(lo), tuple(hi),
                              tuple(float(v) for v in color) if color is not None else None,
                              tuple(str(t) for t in a.get("tags", []))))
    return out


def pick_asset(entries: list[AssetEntry], category: str, width_m: float, depth_m: float, height_m: float,
               color_srgb: tuple[float, float, float] | None) -> AssetEntry | None:
    """The best matching asset of the category, or None when the library has none."""
    candidates = [e for e in entries if e.category == category.lower()]
    if not candidates:
        return None

    def cost(e: AssetEntry) -> float:
        sx, sy, sz = (h - l for l, h in zip(e.bounds_min_m, e.bounds_max_m))
        aspect = abs(math.log(max(width_m, 1e-3) / max(depth_m, 1e-3)) - math.log(sx / sz))
        tall = abs(math.log(max(height_m, 1e-3) / max(width_m, depth_m, 1e-3)) - math.log(sy / max(sx, sz)))
        col = 0.0
        if color_srgb is not None and e.color_srgb is not None:
            col = math.dist(color_srgb, e.color_srgb)
        return aspect + tall + col

    return min(candidates, key=lambda e: (cost(e), e.id))
