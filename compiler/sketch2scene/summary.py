"""A compact, deterministic summary of a bundle model: counts, ranges and checksums.

`sketch2scene info` prints it; the C# tool computes the same fields so the two
readers can be compared on the same bundles.
"""
from __future__ import annotations

import hashlib
import re
from collections import Counter
from typing import Any

import numpy as np

from .bundle.model import Bundle
from .errors import CODES, Problem


def bundle_summary(bundle: Bundle) -> dict[str, Any]:
    """Counts, ranges (meters) and checksums of a bundle model, JSON-ready; the C#
    reader computes the same fields."""
    t = bundle.terrain
    h = t.heights_m()
    return {
        "heightmap_resolution": t.heightmap_resolution,
        "alphamap_resolution": t.alphamap_resolution,
        "terrain_position": list(t.position_m),
        "terrain_size": list(t.size_m),
        "height_min_m": round(float(h.min()), 4),
        "height_max_m": round(float(h.max()), 4),
        "heights_sha256": hashlib.sha256(np.ascontiguousarray(t.heights, "<u2").tobytes()).hexdigest(),
        "splat_sha256": hashlib.sha256(np.ascontiguousarray(t.splat).tobytes()).hexdigest(),
        "layers": [f"{layer.name} ({layer.category})" for layer in t.layers],
        "layer_coverage": [round(float(c), 4) for c in t.splat.reshape(-1, len(t.layers)).mean(axis=0) / 255.0],
        "details": {d.name: int(d.density.astype(np.int64).sum()) for d in bundle.details},
        "tree_prototypes": len(bundle.tree_prototypes),
        "trees": len(bundle.trees),
        "prefabs": len(bundle.prefabs),
        "water_bodies": len(bundle.water),
        "assets": len(bundle.assets),
        "first_prefab": list(bundle.prefabs[0].position_m) if bundle.prefabs else None,
        "last_prefab": list(bundle.prefabs[-1].position_m) if bundle.prefabs else None,
        "first_tree": list(bundle.trees[0].position_m) if bundle.trees else None,
        "last_tree": list(bundle.trees[-1].position_m) if bundle.trees else None,
        "generator": f"{bundle.generator_name} {bundle.generator_version}",
    }


def format_summary(s: dict[str, Any]) -> str:
    """bundle_summary's fields as lines for a terminal."""
    x0, y0, z0 = s["terrain_position"]
    sx, sy, sz = s["terrain_size"]
    lines = [
        f"Bundle by {s['generator']}",
        f"  terrain   {sx:g} x {sz:g} m at ({x0:g}, {y0:g}, {z0:g}), heights {s['height_min_m']:g}..{s['height_max_m']:g} m (terrain height {sy:g} m: the 16-bit range)",
        f"  heightmap {s['heightmap_resolution']}^2 RAW16, alphamap {s['alphamap_resolution']}^2",
        "  layers    " + ", ".join(f"{n} {c:.0%}" for n, c in zip(s["layers"], s["layer_coverage"])),
        f"  water     {s['water_bodies']} bodies",
        f"  objects   {s['prefabs']} prefabs, {s['trees']} trees of {s['tree_prototypes']} prototypes, {s['assets']} assets",
        "  details   " + (", ".join(f"{k}: {v} instances" for k, v in s["details"].items()) or "none"),
    ]
    return "\n".join(lines)


_INSTANCE = re.compile(r"^instance (?P<id>\S+) \((?P<category>[^)]*)\):? (?P<reason>.*)$")


def group_warnings(problems: list[Problem], verbose: bool = False) -> list[str]:
    """Warnings as lines for a terminal: each code's warnings about object instances
    grouped by reason and counted per category ("9 instances under 12 px not placed
    (pine 7, house 2)"), other repeated warnings counted under their first; with
    verbose, every warning on its own line as well."""
    groups: dict[tuple[str, str], list[tuple[Problem, str | None]]] = {}
    for p in problems:
        m = _INSTANCE.match(p.message)
        key = (p.code, m["reason"] if m else p.message if verbose else _shape(p.message))
        groups.setdefault(key, []).append((p, m["category"] if m else None))
    lines: list[str] = []
    for (code, reason), items in groups.items():
        first = items[0][0]
        if len(items) == 1 or verbose:
            lines += [p.format() for p, _ in items]
            continue
        name = CODES[code][0]
        categories = Counter(c for _, c in items if c is not None)
        if categories:
            what = {"is too small to place": f"under {_strip_ge(first.expected)} not placed",
                    "no ground under it": "with no ground under them not placed"}.get(reason, reason)
            per = ", ".join(f"{c} {n}" for c, n in sorted(categories.items(), key=lambda kv: (-kv[1], kv[0])))
            lines.append(f"{code} {name}: {len(items)} instances {what} ({per}); --verbose lists them")
        else:
            lines.append(f"{code} {name}: {len(items)} warnings like: {first.message}; --verbose lists them")
    return lines


def _shape(message: str) -> str:
    """A message with its numbers blanked: warnings that differ only in numbers group."""
    return re.sub(r"\d+(\.\d+)?", "#", message)


def _strip_ge(expected: Any) -> str:
    text = str(expected) if expected is not None else "the minimum size"
    return text[2:].strip() if text.startswith(">=") else text


def world_summary(world) -> dict[str, Any]:
    """The summary of a tiled world (bundle/tiles.World): the grid, the world's extent
    and, per tile j-major, its heights and splat checksums, height range, and which
    trees (indices into placements.json) and prefabs (ids) it holds. Tiles are read
    one at a time."""
    spec = world.spec
    tiles = []
    for i, j in world.indices():
        codes = world.heights(i, j)
        splat = world.splat(i, j)
        h = spec.position_m[1] + codes.astype(np.float64) / 65535.0 * spec.size_m[1]
        tiles.append({
            "index": [i, j],
            "position": world.tile_entry(i, j)["position"],
            "height_min_m": round(float(h.min()), 4),
            "height_max_m": round(float(h.max()), 4),
            "heights_sha256": hashlib.sha256(np.ascontiguousarray(codes, "<u2").tobytes()).hexdigest(),
            "splat_sha256": hashlib.sha256(np.ascontiguousarray(splat).tobytes()).hexdigest(),
            "details": {name: int(d.astype(np.int64).sum()) for name, d in world.details(i, j).items()},
            "trees": [k for k, t in enumerate(spec.trees) if t.tile == (i, j)],
            "prefabs": [p.id for p in spec.prefabs if p.tile == (i, j)],
        })
    return {
        "format": world.manifest["format"],
        "tile_count": list(spec.tile_count),
        "tile_size": list(world.manifest["terrain"]["tile_grid"]["tile_size"]),
        "heightmap_resolution": spec.heightmap_resolution,
        "alphamap_resolution": spec.alphamap_resolution,
        "world_heights": [spec.tile_count[0] * (spec.heightmap_resolution - 1) + 1, spec.tile_count[1] * (spec.heightmap_resolution - 1) + 1],
        "terrain_position": list(spec.position_m),
        "terrain_size": list(spec.size_m),
        "height_min_m": min(t["height_min_m"] for t in tiles),
        "height_max_m": max(t["height_max_m"] for t in tiles),
        "layers": [f"{layer.name} ({layer.category})" for layer in spec.layers],
        "tree_prototypes": len(spec.tree_prototypes),
        "trees": len(spec.trees),
        "prefabs": len(spec.prefabs),
        "water_bodies": len(spec.water),
        "assets": len(spec.assets),
        "tiles": tiles,
        "generator": f"{spec.generator_name} {spec.generator_version}",
    }


def format_world_summary(s: dict[str, Any]) -> str:
    """world_summary's fields as lines for a terminal."""
    x0, y0, z0 = s["terrain_position"]
    sx, sy, sz = s["terrain_size"]
    (n, m), (tw, td) = s["tile_count"], s["tile_size"]
    r = s["heightmap_resolution"]
    lines = [
        f"World by {s['generator']} ({s['format']})",
        f"  terrain   {sx:g} x {sz:g} m at ({x0:g}, {y0:g}, {z0:g}), heights {s['height_min_m']:g}..{s['height_max_m']:g} m (terrain height {sy:g} m: the 16-bit range)",
        f"  grid      {n} x {m} tiles of {tw:g} x {td:g} m, {r}^2 heights each ({s['world_heights'][0]} x {s['world_heights'][1]} in all), alphamap {s['alphamap_resolution']}^2 per tile",
        "  layers    " + ", ".join(s["layers"]),
        f"  water     {s['water_bodies']} bodies",
        f"  objects   {s['prefabs']} prefabs, {s['trees']} trees of {s['tree_prototypes']} prototypes, {s['assets']} assets",
        "  tiles",
    ]
    for t in s["tiles"]:
        i, j = t["index"]
        details = ", ".join(f"{k} {v}" for k, v in t["details"].items())
        lines.append(f"    [{i}, {j}] at ({t['position'][0]:g}, {t['position'][2]:g}): heights {t['height_min_m']:g}..{t['height_max_m']:g} m, "
                     f"{len(t['trees'])} trees, {len(t['prefabs'])} prefabs" + (f", details {details}" if details else "")
                     + f", heights sha256 {t['heights_sha256'][:12]}")
    return "\n".join(lines)
