"""Bundle model -> what Unreal's Landscape import takes (`sketch2scene export-unreal`).

Writes, into one folder (atomically):

    heightmap.png         16-bit grayscale, N x N, N one of Unreal's recommended sizes
    heightmap.r16         the same samples, little-endian RAW
    weightmaps/<layer>.png  one 8-bit weight map per terrain layer (N x N, sum 255)
    landscape.json        size, section/component layout, location/rotation/scale (cm)
    placements.json       prefabs, trees and water in Unreal's frame and units
    assets/<id>.glb       the bundle's assets
    water/<id>.glb        each water body's surface, in world coordinates (spawned at the origin)
    spawn_actors.py       Python-in-Unreal: imports the assets, spawns the actors
    README.md             the import steps with this export's numbers

Frame (frame.py): Unreal (X, Y, Z) cm = 100 * (-x, z, y) of Unity meters, the frame
Unreal's glTF importer gives the .glb assets. Heightmap pixel (column i, row j) lies
at X = location.x + i * scale.x, Y = location.y + j * scale.y; row 0 is the bundle's
south edge, column 0 its east edge. A sample v means
Z = location.z + (v - 32768) * scale.z / 128 (Unreal's LANDSCAPE_ZSCALE = 1/128).
The grids are resampled bilinearly from the bundle, not recompiled.
"""
from __future__ import annotations

import json
import math
from importlib import resources
from pathlib import Path

import numpy as np

from ..bundle.codecs import png_bytes, quantize_weights
from ..bundle.model import Bundle
from ..defaults import UNREAL_Z_MARGIN_CM as Z_MARGIN_CM, UnrealOptions
from ..errors import fail
from ..frame import unity_to_unreal_points, unity_to_unreal_quat, unity_to_unreal_scale
from .common import check_folder_output, replace_folder, resample_blocks
from .gltf_scene import water_glb

EXPORT_FORMAT = "sketch2scene.unreal/1"
MARKER = "landscape.json"
WHAT = "Unreal export"

# Unreal's recommended Landscape sizes (Landscape Technical Guide): overall size in
# vertices -> (quads per section, sections per component (2x2), components per side).
LANDSCAPE_SIZES: dict[int, tuple[int, int, int]] = {
    505: (63, 2, 4),
    1009: (63, 2, 8),
    2017: (63, 2, 16),
    4033: (63, 2, 32),
    8129: (127, 2, 32),
}


def landscape_size_for(resolution: int) -> int:
    """The recommended size nearest a heightmap resolution (ties: the larger)."""
    return min(LANDSCAPE_SIZES, key=lambda n: (abs(n - resolution), -n))


def z_mapping(base_y_m: float, size_y_m: float) -> tuple[float, float]:
    """(location.z cm, scale.z) for heights in [base, base + size] m: scale.z rounded
    up to 3 decimals and location.z to 1 cm, so both can be typed exactly, with the
    16-bit range still covering every height."""
    need = (size_y_m * 100.0 + 2 * Z_MARGIN_CM) * 128.0 / 65534.0
    scale_z = math.ceil(need * 1000.0 - 1e-9) / 1000.0
    return float(round(100.0 * (base_y_m + size_y_m / 2.0))), scale_z


def export_unreal(bundle: Bundle, out_dir, options: UnrealOptions | None = None) -> dict:
    """Write the export folder; returns landscape.json's document."""
    check_folder_output(Path(out_dir), WHAT)
    opts = options or UnrealOptions()
    t = bundle.terrain
    n = opts.size if opts.size is not None else landscape_size_for(t.heightmap_resolution)
    if n not in LANDSCAPE_SIZES:
        raise fail("S2S-E141", "not one of Unreal's recommended Landscape sizes", actual=n, expected=sorted(LANDSCAPE_SIZES))
    qps, sections, comps = LANDSCAPE_SIZES[n]
    x0, y0, z0 = t.position_m
    sx, sy, sz = t.size_m
    files: dict[str, bytes] = {}

    # Heights: bundle codes resampled (corner-aligned vertex grids), in meters, then
    # coded for Unreal's Z mapping. Columns flipped: Unreal X runs west (-x).
    loc_z, scale_z = z_mapping(y0, sy)
    v = np.empty((n, n), np.uint16)
    for r0, codes in resample_blocks(t.heights, n, n, "corners"):
        heights_cm = 100.0 * (y0 + codes[:, ::-1] / 65535.0 * sy)
        blk = np.rint(32768.0 + (heights_cm - loc_z) * 128.0 / scale_z)
        if blk.min() < 0 or blk.max() > 65535:
            raise AssertionError("Unreal Z mapping does not cover the heights")  # z_mapping's margin guarantees it
        v[r0 : r0 + len(blk)] = blk
    files["heightmap.png"] = png_bytes(np.ascontiguousarray(v), "I;16")
    files["heightmap.r16"] = np.ascontiguousarray(v, dtype="<u2").tobytes()

    # Weight maps: the splat's texels sampled at the landscape's vertices, re-quantized
    # so that the layers sum to 255 at every vertex (weight-blended layers).
    weights = np.empty((n, n, len(t.layers)), np.uint8)
    for r0, w in resample_blocks(t.splat, n, n, "vertices_on_texels"):
        weights[r0 : r0 + len(w)] = quantize_weights(w[:, ::-1])
    weightmaps = []
    for k, layer in enumerate(t.layers):
        rel = f"weightmaps/{layer.name}.png"
        files[rel] = png_bytes(np.ascontiguousarray(weights[:, :, k]), "L")
        weightmaps.append({"layer": layer.name, "category": layer.category, "path": rel})

    location = [float(-100.0 * (x0 + sx)), float(100.0 * z0), loc_z]
    scale = [100.0 * sx / (n - 1), 100.0 * sz / (n - 1), scale_z]
    doc = {
        "format": EXPORT_FORMAT,
        "source": {"generator": bundle.generator_name, "version": bundle.generator_version,
                   "heightmap_resolution": t.heightmap_resolution, "position_m": list(t.position_m), "size_m": list(t.size_m)},
        "heightmap": {"png": "heightmap.png", "raw": "heightmap.r16", "size": n, "bits": 16, "raw_byte_order": "little-endian"},
        "layout": {"quads_per_section": qps, "sections_per_component": f"{sections}x{sections}",
                   "component_size_quads": qps * sections, "components": [comps, comps]},
        "transform": {"location_cm": location, "rotation_deg": [0.0, 0.0, 0.0], "scale": scale},
        "z_formula": "Z_cm = location.z + (v - 32768) * scale.z / 128",
        "frame": "Unreal (X, Y, Z) cm = 100 * (-x, z, y) of the bundle's Unity meters; pixel column i -> X, row j -> Y; "
                 "row 0 = south edge, column 0 = east edge",
        "weightmaps": weightmaps,
    }
    files[MARKER] = _dumps(doc)
    files["placements.json"] = _dumps(placements_document(bundle, opts))
    for a in bundle.assets:
        files[f"assets/{a.id}.glb"] = bundle.blobs[a.path]
    for wb in bundle.water:
        data = water_glb(wb)
        if data is not None:
            files[f"water/{wb.id}.glb"] = data
    files["spawn_actors.py"] = resources.files(__package__).joinpath("unreal_spawn.py").read_bytes()
    files["README.md"] = readme(doc).encode()
    replace_folder(files, out_dir, WHAT)
    return doc


def placements_document(bundle: Bundle, opts: UnrealOptions) -> dict:
    """Prefabs, trees and water in Unreal's frame (cm, FQuat x y z w, mesh-axis scale)."""
    asset_of = {p.id: p.asset for p in bundle.tree_prototypes}

    def pose(position_m, quat_xyzw, scale_xyz) -> dict:
        return {"location_cm": _r(unity_to_unreal_points(position_m)), "rotation_quat_xyzw": _r(unity_to_unreal_quat(quat_xyzw), 8),
                "scale": _r(unity_to_unreal_scale(scale_xyz))}

    water = []
    for wb in bundle.water:
        has_mesh = water_glb(wb) is not None
        o = np.asarray(wb.outline_m, np.float64)
        pts = unity_to_unreal_points(np.column_stack([o[:, 0], np.full(len(o), wb.level_m), o[:, 1]]))
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        water.append({"id": wb.id, "level_cm": _r([100.0 * wb.level_m])[0], "outline_cm": _r(pts[:, :2]),
                      **({"file": f"water/{wb.id}.glb"} if has_mesh else {}),
                      "bounds_min_cm": _r(lo), "bounds_max_cm": _r(hi), "color_srgb": list(wb.color_srgb)})
    return {
        "format": "sketch2scene.unreal-placements/1",
        "content_path": opts.content_path,
        "assets": [{"id": a.id, "file": f"assets/{a.id}.glb", "category": a.category} for a in bundle.assets],
        "prefabs": [{"id": p.id, "asset": p.asset, **pose(p.position_m, p.rotation_xyzw, p.scale)} for p in bundle.prefabs],
        "trees": [{"prototype": tr.prototype, "asset": asset_of[tr.prototype],
                   **pose(tr.position_m, [0.0, math.sin(tr.rotation_rad / 2), 0.0, math.cos(tr.rotation_rad / 2)],
                          [tr.width_scale, tr.height_scale, tr.width_scale])} for tr in bundle.trees],
        "water": water,
    }


def _r(a, nd: int = 4) -> list:
    out = np.round(np.asarray(a, dtype=np.float64), nd) + 0.0  # + 0.0: no "-0.0"
    return out.tolist()


def _dumps(doc) -> bytes:
    return (json.dumps(doc, indent=2, sort_keys=True, allow_nan=False) + "\n").encode()


def readme(doc: dict) -> str:
    """The export folder's README.md: how to import landscape.json's heightmap,
    weightmaps and placements into Unreal's Landscape tool, with its numbers."""
    h, lay, tr = doc["heightmap"], doc["layout"], doc["transform"]
    loc, sc = tr["location_cm"], tr["scale"]
    layers = "\n".join(f"   - `{w['path']}` -> layer `{w['layer']}` ({w['category']})" for w in doc["weightmaps"])
    return f"""# Sketch2Scene -> Unreal Engine Landscape

Made by `sketch2scene export-unreal` from a bundle ({doc['source']['heightmap_resolution']}^2 heightmap,
{doc['source']['size_m'][0]:g} x {doc['source']['size_m'][2]:g} m, height range {doc['source']['size_m'][1]:g} m),
resampled to {h['size']} x {h['size']}, one of Unreal's recommended sizes.

## 1. Landscape (Landscape Mode > Manage > New > Import from File)

1. Heightmap File: `heightmap.png` (16-bit grayscale; `heightmap.r16` is the same, RAW little-endian).
2. Layout: Section Size **{lay['quads_per_section']}x{lay['quads_per_section']} quads**, Sections Per Component
   **{lay['sections_per_component']}**, Number of Components **{lay['components'][0]} x {lay['components'][1]}**
   (Overall Resolution {h['size']} x {h['size']}).
3. Location (cm): X **{loc[0]:.4f}**, Y **{loc[1]:.4f}**, Z **{loc[2]:.1f}**; Rotation 0, 0, 0.
4. Scale: X **{sc[0]:.6f}**, Y **{sc[1]:.6f}**, Z **{sc[2]:.3f}** (type every digit given).
5. Material: any landscape material with weight-blended layers named as below; in the
   Layers list pick each layer's weight map:
{layers}
6. Import.

Heights: a sample v lands at `Z = {loc[2]:.1f} + (v - 32768) * {sc[2]:.3f} / 128` cm, which reproduces the
bundle's heights within one 16-bit step.

## 2. Actors (prefabs, trees, water)

Tools > Execute Python Script... > `spawn_actors.py` (needs the Python Editor Script Plugin).
It imports `assets/*.glb` into the content path of `placements.json`, spawns a
StaticMeshActor per prefab and per tree (outliner folder Sketch2Scene), and each water
body's surface (`water/<id>.glb`, its outline at its level, spawned at the origin: its
vertices are world positions); for Unreal's Water plugin, draw a Water Body Lake
through the `outline_cm` points instead. Running it again replaces what it spawned.

## Frame

{doc['frame']}. `placements.json` holds locations in cm, rotations as FQuat (x, y, z, w)
and scales along the imported meshes' axes.
"""
