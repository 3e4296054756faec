"""Render a synthetic world into a scene folder by real ray casting (trimesh + Embree).

The camera is written out from the scene-format formulas directly, not imported
from the compiler, to keep the generator an independent check.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh
from PIL import Image

from .monocular import MonocularOptions, to_monocular
from .raycast import cast
from .world import CLASS_COLORS, CLASSES, SynthOptions, World, make_world

KIND_TERRAIN, KIND_WATER, KIND_SKIRT = -1, -2, -3


@dataclass
class Hits:
    depth: np.ndarray  # (H, W), NaN = no hit
    kind: np.ndarray  # int (H, W): object id > 0, KIND_TERRAIN, KIND_WATER, 0 = none
    location: np.ndarray  # (H, W, 3)
    normal: np.ndarray  # (H, W, 3)


def _terrain_mesh(world: World) -> trimesh.Trimesh:
    g = world.heights_m.shape[0]
    xs = world.x0_m + np.arange(g) * world.cell_m
    zs = world.z0_m + np.arange(g) * world.cell_m
    X, Z = np.meshgrid(xs, zs)
    verts = np.stack([X, world.heights_m, Z], axis=-1).reshape(-1, 3)
    idx = np.arange(g * g).reshape(g, g)
    a, b, c, d = idx[:-1, :-1], idx[:-1, 1:], idx[1:, :-1], idx[1:, 1:]
    faces = np.concatenate([np.stack([a, c, b], -1).reshape(-1, 3), np.stack([b, c, d], -1).reshape(-1, 3)])
    return trimesh.Trimesh(verts, faces, process=False)


def _skirt_mesh(world: World) -> trimesh.Trimesh:
    """Vertical walls around the terrain down to a floor, as the sides of an
    isometric diorama: rays must not slip under the terrain's edge."""
    g = world.heights_m.shape[0]
    floor = float(world.heights_m.min()) - 10.0
    xs = world.x0_m + np.arange(g) * world.cell_m
    zs = world.z0_m + np.arange(g) * world.cell_m
    h = world.heights_m
    edges = [np.stack([xs, h[0], np.full(g, zs[0])], -1), np.stack([np.full(g, xs[-1]), h[:, -1], zs], -1),
             np.stack([xs[::-1], h[-1, ::-1], np.full(g, zs[-1])], -1), np.stack([np.full(g, xs[0]), h[::-1, 0], zs[::-1]], -1)]
    top = np.concatenate(edges)
    bottom = top.copy()
    bottom[:, 1] = floor
    n = len(top)
    verts = np.concatenate([top, bottom])
    i = np.arange(n)
    j = (i + 1) % n
    faces = np.concatenate([np.stack([i, j, i + n], -1), np.stack([j, j + n, i + n], -1)])
    return trimesh.Trimesh(verts, faces, process=False)


def _object_mesh(obj) -> trimesh.Trimesh:
    x, y, z = obj.position_m
    if obj.shape in ("box", "deck"):
        w, d = obj.size_m
        sink = 2.0 if obj.shape == "box" else 0.0  # a box extends 2 m into the ground; a deck floats
        box = trimesh.creation.box((w, obj.height_m + sink, d))
        # trimesh is right-handed in math terms; build the rotation from the same
        # corner formula as the footprint: local x -> (cos, -sin), local z -> (sin, cos).
        c, s = math.cos(obj.yaw_rad), math.sin(obj.yaw_rad)
        m = np.eye(4)
        m[:3, :3] = [[c, 0, s], [0, 1, 0], [-s, 0, c]]
        m[:3, 3] = (x, y + (obj.height_m - sink) / 2, z)
        box.apply_transform(m)
        return box
    crown_r = obj.size_m[0] / 2
    trunk_h = obj.height_m * 0.35
    trunk = trimesh.creation.cylinder(radius=0.35, height=trunk_h + 1.0, sections=8)
    trunk.apply_transform(trimesh.transformations.rotation_matrix(-np.pi / 2, [1, 0, 0]))
    trunk.apply_translation((x, y + (trunk_h - 1.0) / 2, z))
    crown = trimesh.creation.cone(radius=crown_r, height=obj.height_m - trunk_h, sections=12)
    crown.apply_transform(trimesh.transformations.rotation_matrix(-np.pi / 2, [1, 0, 0]))
    crown.apply_translation((x, y + trunk_h, z))
    return trimesh.util.concatenate([trunk, crown])


def camera_vectors(az: float, el: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    f = np.array([math.sin(az) * math.cos(el), -math.sin(el), math.cos(az) * math.cos(el)])
    r = np.array([math.cos(az), 0.0, -math.sin(az)])
    u = np.array([math.sin(az) * math.sin(el), math.cos(el), math.cos(az) * math.sin(el)])
    return f, r, u


def _meshes(world: World) -> tuple[list, list]:
    size = world.options.terrain_size_m
    base = [(_terrain_mesh(world), KIND_TERRAIN), (_skirt_mesh(world), KIND_SKIRT)]
    if world.water_level_m is not None:
        lv = world.water_level_m
        x0, z0 = world.x0_m, world.z0_m
        base.append((trimesh.Trimesh([[x0, lv, z0], [x0 + size, lv, z0], [x0 + size, lv, z0 + size], [x0, lv, z0 + size]],
                                     [[0, 2, 1], [0, 3, 2]], process=False), KIND_WATER))
    return base, [(_object_mesh(o), o.id) for o in world.objects]


def _origins(center, r, u, f, s: float, w_px: int, h_px: int, far: float) -> np.ndarray:
    cols, rows = np.meshgrid(np.arange(w_px), np.arange(h_px))
    x_off = ((cols + 0.5) - w_px / 2) * s
    y_off = (h_px / 2 - (rows + 0.5)) * s
    return (np.asarray(center) + x_off[..., None] * r + y_off[..., None] * u - far * f).reshape(-1, 3)


def _ground_labels(world: World, origins, f, t_base, k_base) -> np.ndarray:
    hit = origins + np.nan_to_num(t_base)[:, None] * f
    labels = np.full(len(origins), 255, np.uint8)
    on_terrain = k_base == KIND_TERRAIN
    labels[on_terrain] = world.label_at(hit[on_terrain, 0], hit[on_terrain, 2])
    labels[k_base == KIND_WATER] = CLASSES.index("water")
    return labels


def _shade(world: World, kinds, normals, labels, shape_hw, seed: int) -> np.ndarray:
    """Lambert-shaded sRGB uint8 (H, W, 3) with a little grain, white background."""
    h_px, w_px = shape_hw
    light = np.array([-0.4, 0.8, 0.45])
    light /= np.linalg.norm(light)
    palette = np.array([CLASS_COLORS[c] for c in CLASSES] + [(1, 1, 1)])
    grain = 1.0 + 0.06 * np.random.default_rng(seed + 17).standard_normal(h_px * w_px)
    col = palette[np.where(labels.reshape(-1) == 255, len(CLASSES), labels.reshape(-1))].copy()
    for o in world.objects:
        col[kinds == o.id] = o.color
    lam = 0.45 + 0.55 * np.clip(np.abs(normals @ light), 0, 1)
    img = np.clip(col * (lam * grain)[:, None], 0, 1)
    img[kinds == 0] = (1.0, 1.0, 1.0)
    img[kinds == KIND_SKIRT] = np.array([0.42, 0.33, 0.25])[None] * lam[kinds == KIND_SKIRT, None]
    return np.rint(img * 255).astype(np.uint8).reshape(h_px, w_px, 3)


def render_view(world: World, azimuth_deg: float, elevation_deg: float, pixel_size_m: float,
                center_m, width_px: int, height_px: int) -> np.ndarray:
    """The world seen by a given orthographic camera: sRGB uint8 (H, W, 3)."""
    f, r, u = camera_vectors(math.radians(azimuth_deg), math.radians(elevation_deg))
    base, objs = _meshes(world)
    far = 4.0 * (world.options.terrain_size_m + world.options.relief_m + float(np.ptp(world.heights_m)))
    origins = _origins(center_m, r, u, f, pixel_size_m, width_px, height_px, far)
    t_ref, k_ref, n_ref = cast(base + objs, origins, f)
    t_base, k_base, _ = cast(base, origins, f) if objs else (t_ref, k_ref, n_ref)
    labels = _ground_labels(world, origins, f, t_base, k_base)
    return _shade(world, k_ref, n_ref, labels, (height_px, width_px), world.options.seed)


def render_scene(world: World, out_dir: Path, prompt: str | None = None) -> dict:
    """Write the scene folder (scene.json, images, depth, labels, objects.json) and
    ground_truth/ beside it; returns the scene document."""
    opts = world.options
    out_dir = Path(out_dir)
    (out_dir / "ground_truth").mkdir(parents=True, exist_ok=True)
    az, el = math.radians(opts.azimuth_deg), math.radians(opts.elevation_deg)
    f, r, u = camera_vectors(az, el)
    size = opts.terrain_size_m
    base_meshes, obj_meshes = _meshes(world)

    # Camera center: where the ray through the terrain's middle meets the surface.
    mid = np.array([world.x0_m + size / 2, float(world.height_at(world.x0_m + size / 2, world.z0_m + size / 2)), world.z0_m + size / 2])
    far = 4.0 * (size + opts.relief_m + float(np.ptp(world.heights_m)))
    t_c, _, _ = cast(base_meshes, (mid - far * f)[None], f)
    center = mid - far * f + (t_c[0] if np.isfinite(t_c[0]) else far) * f
    # Pixel size and image height so that the whole terrain square is in view.
    top = max(float(world.heights_m.max()) + 16.0, max((o.position_m[1] + o.height_m + 1.0 for o in world.objects), default=0.0))
    corners = np.array([[world.x0_m + dx, y, world.z0_m + dz] for dx in (0, size) for dz in (0, size)
                        for y in (float(world.heights_m.min()), top)])
    rel = corners - center
    w_px = opts.size_px
    s = 2.0 * np.abs(rel @ r).max() / w_px * 1.02
    h_px = int(2 * math.ceil(np.abs(rel @ u).max() / s) + 4)
    origins = _origins(center, r, u, f, s, w_px, h_px, far)

    t_base, k_base, n_base = cast(base_meshes, origins, f)
    t_ref, k_ref, n_ref = cast(base_meshes + obj_meshes, origins, f) if obj_meshes else (t_base, k_base, n_base)
    depth = (t_base - far).reshape(h_px, w_px)
    labels = _ground_labels(world, origins, f, t_base, k_base).reshape(h_px, w_px)
    basemap = _shade(world, k_base, n_base, labels, (h_px, w_px), opts.seed)
    reference = _shade(world, k_ref, n_ref, labels, (h_px, w_px), opts.seed)
    Image.fromarray(basemap).save(out_dir / "basemap.png")
    Image.fromarray(reference).save(out_dir / "image.png")
    Image.fromarray(labels, mode="L").save(out_dir / "terrain_labels.png")

    depth_doc = _write_depth(out_dir, depth, opts)
    instances = _instances(k_ref.reshape(h_px, w_px), world)
    (out_dir / "objects.json").write_text(json.dumps({"instances": instances}))
    doc = {
        "format": "sketch2scene.scene/1",
        "camera": {"projection": "orthographic", "azimuth_deg": opts.azimuth_deg, "elevation_deg": opts.elevation_deg,
                   "pixel_size_m": float(s), "center_m": [float(v) for v in center]},
        "images": {"reference": "image.png", "basemap": "basemap.png"},
        "depth": depth_doc,
        "terrain_labels": {"path": "terrain_labels.png", "classes": CLASSES},
        "objects": {"path": "objects.json"},
        "terrain": {"size_m": [size, size]},
        "prompt": prompt if prompt is not None else "synthetic temperate valley with a lake, a road, houses and trees",
        "seed": opts.seed,
    }
    gt = out_dir / "ground_truth"
    np.save(gt / "heightmap.npy", world.heights_m)
    np.save(gt / "labels.npy", world.labels)
    truth = {
        "extent_m": [world.x0_m, world.z0_m, size], "classes": CLASSES, "water_level_m": world.water_level_m,
        "depth_affine": depth_doc.get("_truth"),
        **({"depth_model": depth_doc["_model"]} if "_model" in depth_doc else {}),
        **({"features": world.features} if world.features else {}),
        "objects": [{"id": o.id, "category": o.category, "position_m": list(o.position_m), "footprint_m": o.footprint_m,
                     "height_m": o.height_m, "yaw_rad": o.yaw_rad, "size_m": list(o.size_m),
                     "visible_px": int((k_ref == o.id).sum())} for o in world.objects],
    }
    depth_doc.pop("_truth", None)
    depth_doc.pop("_model", None)
    if _monocular_kind(opts) is not None:
        # The true metric depth beside the stored one, and which ground no camera ray reaches.
        np.save(gt / "depth_m.npy", depth.astype(np.float32))
        np.save(gt / "hidden.npy", hidden_ground(world, opts.azimuth_deg, opts.elevation_deg))
    (gt / "truth.json").write_text(json.dumps(truth, indent=2))
    (out_dir / "scene.json").write_text(json.dumps(doc, indent=2))
    return doc


def _monocular_kind(opts) -> str | None:
    """The monocular model kind a scene's depth is made with, None for the gentle
    generator's metric and fixed-affine depth (kept as it was)."""
    if isinstance(opts, SynthOptions) and opts.depth_kind in ("metric", "affine"):
        return None
    return opts.depth_kind


def _write_depth(out_dir: Path, depth: np.ndarray, opts) -> dict:
    kind = _monocular_kind(opts)
    d = depth.copy()
    if kind is None:
        doc: dict = {"kind": opts.depth_kind}
        if opts.depth_kind == "affine":
            a, b = 0.37, -5.0  # true = a * stored + b, as a monocular model would give up to scale and shift
            d = (d - b) / a
            doc["_truth"] = {"a": a, "b": b}
    else:
        d, model = to_monocular(depth, kind, getattr(opts, "depth", MonocularOptions()), opts.seed)
        # The loader knows metric, affine and disparity; the noisy kind is affine depth.
        doc = {"kind": "affine" if kind == "noisy_affine" else kind, "_model": model}
        if kind in ("affine", "noisy_affine"):
            doc["_truth"] = {"a": model["a"], "b": model["b"]}
    if opts.depth_format == "exr":
        import OpenEXR

        exr = OpenEXR.File({"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}, {"Z": d.astype(np.float32)})
        exr.write(str(out_dir / "depth.exr"))
        doc["path"] = "depth.exr"
    elif opts.depth_format == "npy":
        np.save(out_dir / "depth.npy", d.astype(np.float32))
        doc["path"] = "depth.npy"
    else:
        finite = d[np.isfinite(d)]
        lo, hi = float(finite.min()), float(finite.max())
        scale = (hi - lo) / 65534.0
        q = np.where(np.isfinite(d), np.rint((d - lo) / scale), 0).astype(np.uint16)
        Image.fromarray(q).save(out_dir / "depth.png")
        doc.update(path="depth.png", scale_m=scale, offset_m=lo)
    return doc


def _rle_column_major(mask: np.ndarray) -> list[int]:
    """COCO uncompressed RLE counts: column-major runs, starting with a run of zeros."""
    flat = mask.T.reshape(-1)
    change = np.flatnonzero(flat[1:] != flat[:-1]) + 1
    runs = np.diff(np.concatenate([[0], change, [flat.size]]))
    if flat.size and flat[0]:
        runs = np.concatenate([[0], runs])
    return [int(c) for c in runs]


def _instances(kinds: np.ndarray, world: World) -> list[dict]:
    out = []
    h, w = kinds.shape
    for o in world.objects:
        mask = kinds == o.id
        if not mask.any():
            continue
        ys, xs = np.nonzero(mask)
        out.append({"id": str(o.id), "category": o.category, "score": 1.0,
                    "bbox": [int(xs.min()), int(ys.min()), int(xs.max() - xs.min() + 1), int(ys.max() - ys.min() + 1)],
                    "segmentation": {"size": [h, w], "counts": _rle_column_major(mask)}})
    return out


def hidden_ground(world: World, azimuth_deg: float, elevation_deg: float) -> np.ndarray:
    """Terrain grid vertices (G, G) bool that no camera ray reaches: the ray from
    the vertex back towards the camera meets the terrain (objects ignored). Water
    vertices count by their bed."""
    f, _, _ = camera_vectors(math.radians(azimuth_deg), math.radians(elevation_deg))
    g = world.heights_m.shape[0]
    xs = world.x0_m + np.arange(g) * world.cell_m
    zs = world.z0_m + np.arange(g) * world.cell_m
    X, Z = np.meshgrid(xs, zs)
    # Start a little off the surface (1 cm up, along the ray) so the vertex's own faces do not count.
    origins = np.stack([X, world.heights_m + 0.01, Z], -1).reshape(-1, 3) - 0.05 * f
    t, _, _ = cast([(_terrain_mesh(world), KIND_TERRAIN)], origins, -f)
    return np.isfinite(t).reshape(g, g)


def synthesize(out_dir: Path, opts) -> World:
    """Make a world (SynthOptions: the gentle generator; RuggedOptions: rugged
    ground) and render its scene folder."""
    from .rugged import RuggedOptions, make_rugged_world, scene_prompt

    if isinstance(opts, RuggedOptions):
        world = make_rugged_world(opts)
        render_scene(world, out_dir, prompt=scene_prompt(opts))
    else:
        world = make_world(opts)
        render_scene(world, out_dir)
    return world
