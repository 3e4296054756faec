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
    x0, y0, z0 = s["terrain_position"]
    sx, sy, sz = s["terrain_size"]
    lines = [
        f"Bundle by {s['generator']}",
        f"  terrain   {sx:g} x {sz:g} m at ({x0:g}, {y0:g}, {z0:g}), heights {s['height_min_m']:g}..{s['height_max_m']:g} m (range {sy:g} m)",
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
