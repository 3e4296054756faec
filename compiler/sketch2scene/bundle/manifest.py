"""Model <-> JSON documents (manifest.json, placements.json) and the bundle's file layout.

Pure data conversion; no file access. Floats are rounded to fixed decimals so that
the same model always gives the same bytes and a re-read model writes identically.
"""
from __future__ import annotations

import json
from typing import Any

from .model import (
    BUNDLE_FORMAT,
    PLACEMENTS_FORMAT,
    WORLD_PLACEMENTS_FORMAT,
    Asset,
    Bundle,
    DetailLayer,
    Prefab,
    Terrain,
    TerrainLayer,
    TreeInstance,
    TreePrototype,
    WaterBody,
)

HEIGHTMAP_PATH = "terrain/heightmap.r16"
PLACEMENTS_PATH = "placements.json"
REPORT_PATH = "build-report.json"
MANIFEST_PATH = "manifest.json"

# --heightmap-format value -> the manifest encoding of the copy beside the RAW16
# ("raw16" alone adds none), and each encoding's path.
HEIGHTMAP_FORMATS = {"raw16": None, "png16": "png16", "exr": "exr32f"}
HEIGHTMAP_COPY_PATHS = {"png16": "terrain/heightmap.png", "exr32f": "terrain/heightmap.exr"}


def heightmap_copies_for(formats) -> tuple[str, ...]:
    """--heightmap-format values (any order, repeats allowed) -> the model's copies,
    in the fixed order png16, exr32f. Raises ValueError on an unknown format."""
    unknown = [f for f in formats if f not in HEIGHTMAP_FORMATS]
    if unknown:
        raise ValueError(f"unknown heightmap format {unknown[0]!r}; choose from {', '.join(HEIGHTMAP_FORMATS)}")
    wanted = {HEIGHTMAP_FORMATS[f] for f in formats} - {None}
    return tuple(e for e in HEIGHTMAP_COPY_PATHS if e in wanted)


def splat_path(k: int) -> str:
    """Bundle path of the k-th splatmap (layers 4k..4k+3 in R, G, B, A)."""
    return f"terrain/splat_{k}.png"


def detail_density_path(name: str) -> str:
    """Bundle path of a detail layer's density map."""
    return f"details/{name}.png"


def _f(x: float, nd: int = 6) -> float:
    v = round(float(x), nd)
    return 0.0 if v == 0 else v  # no "-0.0" in the output


def _v(xs, nd: int = 6) -> list[float]:
    return [_f(x, nd) for x in xs]


def dumps(doc: Any) -> bytes:
    """Canonical JSON bytes: sorted keys, two-space indent, UTF-8, trailing newline."""
    return (json.dumps(doc, indent=2, sort_keys=True, ensure_ascii=False, allow_nan=False) + "\n").encode()


def layer_to_json(layer: TerrainLayer) -> dict[str, Any]:
    """manifest.json's record of a terrain layer (docs/bundle-format.md)."""
    d: dict[str, Any] = {
        "name": layer.name,
        "category": layer.category,
        "albedo": layer.albedo,
        "tile_size": _v(layer.tile_size_m),
        "tile_offset": _v(layer.tile_offset_m),
        "metallic": _f(layer.metallic),
        "smoothness": _f(layer.smoothness),
    }
    if layer.normal is not None:
        d["normal"] = layer.normal
        d["normal_scale"] = _f(layer.normal_scale)
    if layer.mean_color_srgb is not None:
        d["mean_color"] = _v(layer.mean_color_srgb, 4)
    return d


# Unity's frame, as every manifest (one terrain or a world) states it.
COORDINATE_SYSTEM = {"handedness": "left", "up": "+Y", "north": "+Z", "east": "+X", "units": "meters"}


def manifest_document(bundle: Bundle, files: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """The manifest of `bundle`; `files` maps every other file to {sha256, bytes}."""
    t = bundle.terrain
    n_splat = (len(t.layers) + 3) // 4
    return {
        "format": BUNDLE_FORMAT,
        "generator": {"name": bundle.generator_name, "version": bundle.generator_version},
        "coordinate_system": dict(COORDINATE_SYSTEM),
        "terrain": {
            "position": _v(t.position_m),
            "size": _v(t.size_m),
            "heightmap": {"path": HEIGHTMAP_PATH, "resolution": t.heightmap_resolution, "encoding": "r16le"},
            **({"heightmap_copies": [{"path": HEIGHTMAP_COPY_PATHS[e], "encoding": e, "resolution": t.heightmap_resolution}
                                     for e in t.heightmap_copies]} if t.heightmap_copies else {}),
            "alphamap_resolution": t.alphamap_resolution,
            "splatmaps": [{"path": splat_path(k)} for k in range(n_splat)],
            "layers": [layer_to_json(layer) for layer in t.layers],
        },
        **shared_sections(bundle, lambda d: {"path": detail_density_path(d.name), "resolution": d.resolution}),
        "placements": PLACEMENTS_PATH,
        "report": REPORT_PATH,
        "files": files,
    }


def shared_sections(bundle, density_of) -> dict[str, Any]:
    """The manifest sections a single-terrain bundle and a tiled world share: details,
    trees, water and assets. `bundle` is anything with the Bundle's `details`,
    `tree_prototypes`, `water` and `assets`; `density_of(detail)` gives the density
    fields that differ (v1: path and resolution; v1.1: resolution only)."""
    return {
        "details": [
            {
                "name": d.name,
                "category": d.category,
                "render_mode": d.render_mode,
                **({"texture": d.texture} if d.texture else {}),
                **({"asset": d.asset} if d.asset else {}),
                "density": {
                    **density_of(d),
                    "encoding": "u8_instance_count",
                    "max_per_cell": d.max_per_cell,
                },
                "min_width": _f(d.min_width_m),
                "max_width": _f(d.max_width_m),
                "min_height": _f(d.min_height_m),
                "max_height": _f(d.max_height_m),
                "healthy_color": _v(d.healthy_color_srgb, 4),
                "dry_color": _v(d.dry_color_srgb, 4),
                "noise_spread": _f(d.noise_spread),
            }
            for d in bundle.details
        ],
        "trees": {"prototypes": [{"id": p.id, "asset": p.asset, "bend_factor": _f(p.bend_factor)} for p in bundle.tree_prototypes]},
        "water": [
            {
                "id": w.id,
                "level": _f(w.level_m),
                "outline": [_v(p, 4) for p in w.outline_m],
                "color": _v(w.color_srgb, 4),
                "area_m2": _f(w.area_m2, 2),
            }
            for w in bundle.water
        ],
        "assets": [
            {"id": a.id, "path": a.path, "category": a.category, "bounds": {"min": _v(a.bounds_min_m), "max": _v(a.bounds_max_m)}}
            for a in bundle.assets
        ],
    }


def placements_document(bundle: Bundle, tile_of=None) -> dict[str, Any]:
    """placements.json of `bundle` (anything with `prefabs` and `trees`). With
    `tile_of(instance) -> (i, j)` it is the tiled world's (format 1.1): every prefab
    and tree carries its tile."""
    tile = (lambda x: {"tile": list(tile_of(x))}) if tile_of is not None else (lambda x: {})
    return {
        "format": PLACEMENTS_FORMAT if tile_of is None else WORLD_PLACEMENTS_FORMAT,
        "prefabs": [
            {
                "id": p.id,
                "asset": p.asset,
                "category": p.category,
                "position": _v(p.position_m),
                "rotation": _v(p.rotation_xyzw, 7),
                "scale": _v(p.scale),
                "footprint": [_v(q, 4) for q in p.footprint_m],
                **({"source": p.source} if p.source is not None else {}),
                **tile(p),
            }
            for p in bundle.prefabs
        ],
        "trees": [
            {
                "prototype": t.prototype,
                "position": _v(t.position_m),
                "width_scale": _f(t.width_scale),
                "height_scale": _f(t.height_scale),
                "rotation_rad": _f(t.rotation_rad),
                "color": _v(t.color_srgb, 4),
                **tile(t),
            }
            for t in bundle.trees
        ],
    }


# ---------------------------------------------------------------- documents -> model parts


def _t(xs) -> tuple[float, ...]:
    return tuple(float(x) for x in xs)


def layers_from_json(items: list[dict[str, Any]]) -> list[TerrainLayer]:
    """Terrain layers of manifest.json's records (already checked against the schema)."""
    return [
        TerrainLayer(
            name=d["name"],
            category=d["category"],
            albedo=d["albedo"],
            tile_size_m=_t(d["tile_size"]),
            tile_offset_m=_t(d["tile_offset"]),
            normal=d.get("normal"),
            normal_scale=float(d.get("normal_scale", 1.0)),
            metallic=float(d["metallic"]),
            smoothness=float(d["smoothness"]),
            mean_color_srgb=_t(d["mean_color"]) if "mean_color" in d else None,
        )
        for d in items
    ]


def model_from_documents(manifest: dict[str, Any], placements: dict[str, Any], terrain: Terrain,
                         densities: dict[str, Any], blobs: dict[str, bytes], report: dict[str, Any]) -> Bundle:
    """Assemble a Bundle from parsed documents and already-decoded arrays."""
    details = [
        DetailLayer(
            name=d["name"], category=d["category"], render_mode=d["render_mode"], density=densities[d["name"]],
            max_per_cell=int(d["density"]["max_per_cell"]), texture=d.get("texture"), asset=d.get("asset"),
            min_width_m=float(d["min_width"]), max_width_m=float(d["max_width"]),
            min_height_m=float(d["min_height"]), max_height_m=float(d["max_height"]),
            healthy_color_srgb=_t(d["healthy_color"]), dry_color_srgb=_t(d["dry_color"]),
            noise_spread=float(d["noise_spread"]),
        )
        for d in manifest["details"]
    ]
    return Bundle(
        terrain=terrain,
        generator_name=manifest["generator"]["name"],
        generator_version=manifest["generator"]["version"],
        details=details,
        tree_prototypes=[TreePrototype(p["id"], p["asset"], float(p["bend_factor"])) for p in manifest["trees"]["prototypes"]],
        trees=[
            TreeInstance(t["prototype"], _t(t["position"]), float(t["width_scale"]), float(t["height_scale"]),
                         float(t["rotation_rad"]), _t(t["color"]))
            for t in placements["trees"]
        ],
        prefabs=[
            Prefab(p["id"], p["asset"], p["category"], _t(p["position"]), _t(p["rotation"]), _t(p["scale"]),
                   [_t(q) for q in p["footprint"]], p.get("source"))
            for p in placements["prefabs"]
        ],
        water=[WaterBody(w["id"], float(w["level"]), [_t(q) for q in w["outline"]], _t(w["color"]), float(w["area_m2"]))
               for w in manifest["water"]],
        assets=[Asset(a["id"], a["path"], a["category"], _t(a["bounds"]["min"]), _t(a["bounds"]["max"]))
                for a in manifest["assets"]],
        blobs=blobs,
        report=report,
    )
