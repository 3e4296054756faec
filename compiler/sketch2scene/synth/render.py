"""A synthetic world's scene folder and its ground truth: the world renderer's
scene folder (`world.render`), with the depth stored as the generator's options
ask (metric, affine, a monocular model's) and ground_truth/ beside it.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..world.model import CLASSES, World
from ..world.render import camera_vectors, hidden_ground, render, write_scene  # noqa: F401  (re-exported)
from .monocular import MonocularOptions, to_monocular
from .world import SynthOptions, make_world

DEFAULT_PROMPT = "synthetic temperate valley with a lake, a road, houses and trees"


def render_scene(world: World, out_dir: Path, prompt: str | None = None) -> dict:
    """Write the scene folder (scene.json, images, depth, labels, objects.json) and
    ground_truth/ beside it; returns the scene document."""
    opts = world.options
    out_dir = Path(out_dir)
    (out_dir / "ground_truth").mkdir(parents=True, exist_ok=True)
    rendering = render(world)
    depth = rendering.depth_m
    depth_doc = _write_depth(out_dir, depth, opts)
    truth_affine, model = depth_doc.pop("_truth", None), depth_doc.pop("_model", None)
    doc = write_scene(world, out_dir, prompt if prompt is not None else DEFAULT_PROMPT, rendering, depth_doc)
    kinds = rendering.kinds
    gt = out_dir / "ground_truth"
    np.save(gt / "heightmap.npy", world.heights_m)
    np.save(gt / "labels.npy", world.labels)
    size = opts.terrain_size_m
    truth = {
        "extent_m": [world.x0_m, world.z0_m, size], "classes": CLASSES, "water_level_m": world.water_level_m,
        "depth_affine": truth_affine,
        **({"depth_model": model} if model is not None else {}),
        **({"features": world.features} if world.features else {}),
        "objects": [{"id": o.id, "category": o.category, "position_m": list(o.position_m), "footprint_m": o.footprint_m,
                     "height_m": o.height_m, "yaw_rad": o.yaw_rad, "size_m": list(o.size_m),
                     "visible_px": int((kinds == o.id).sum())} for o in world.objects],
    }
    if _monocular_kind(opts) is not None:
        # The true metric depth beside the stored one, and which ground no camera ray reaches.
        np.save(gt / "depth_m.npy", depth.astype(np.float32))
        np.save(gt / "hidden.npy", hidden_ground(world, opts.azimuth_deg, opts.elevation_deg))
    (gt / "truth.json").write_text(json.dumps(truth, indent=2))
    return doc


def _monocular_kind(opts) -> str | None:
    """The monocular model kind a scene's depth is made with, None for the gentle
    generator's metric and fixed-affine depth (kept as it was) and for worlds
    without a depth kind (metric: the sketch's)."""
    kind = getattr(opts, "depth_kind", None)
    if kind is None or (isinstance(opts, SynthOptions) and kind in ("metric", "affine")):
        return None
    return kind


def _write_depth(out_dir: Path, depth: np.ndarray, opts) -> dict:
    kind = _monocular_kind(opts)
    d = depth.copy()
    if kind is None:
        doc: dict = {"kind": getattr(opts, "depth_kind", "metric")}
        if doc["kind"] == "affine":
            a, b = 0.37, -5.0  # true = a * stored + b, as a monocular model would give up to scale and shift
            d = (d - b) / a
            doc["_truth"] = {"a": a, "b": b}
    else:
        d, model = to_monocular(depth, kind, getattr(opts, "depth", MonocularOptions()), opts.seed)
        # The loader knows metric, affine and disparity; the noisy kinds are their clean ones.
        doc = {"kind": {"noisy_affine": "affine", "noisy_disparity": "disparity"}.get(kind, kind), "_model": model}
        if kind in ("affine", "noisy_affine"):
            doc["_truth"] = {"a": model["a"], "b": model["b"]}
    depth_format = getattr(opts, "depth_format", "exr")
    if depth_format == "exr":
        import OpenEXR

        exr = OpenEXR.File({"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}, {"Z": d.astype(np.float32)})
        exr.write(str(out_dir / "depth.exr"))
        doc["path"] = "depth.exr"
    elif depth_format == "npy":
        np.save(out_dir / "depth.npy", d.astype(np.float32))
        doc["path"] = "depth.npy"
    else:
        finite = d[np.isfinite(d)]
        lo, hi = float(finite.min()), float(finite.max())
        scale = (hi - lo) / 65534.0
        q = np.where(np.isfinite(d), np.rint((d - lo) / scale), 0).astype(np.uint16)
        from PIL import Image

        Image.fromarray(q).save(out_dir / "depth.png")
        doc.update(path="depth.png", scale_m=scale, offset_m=lo)
    return doc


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


def split_world(world: World, count: int) -> dict[tuple[int, int], World]:
    """The world cut into count x count square parts, (i, j) -> World (i east, j
    north), neighbours sharing their edge vertices; each keeps the objects whose
    footprint lies wholly inside it."""
    from dataclasses import replace

    g = world.heights_m.shape[0]
    if (g - 1) % count:
        raise ValueError(f"a grid of {g} vertices does not split into {count} parts")
    k = (g - 1) // count
    side = world.options.terrain_size_m / count
    parts = {}
    for j in range(count):
        for i in range(count):
            x0, z0 = world.x0_m + i * side, world.z0_m + j * side
            inside = [o for o in world.objects
                      if all(x0 <= x <= x0 + side and z0 <= z <= z0 + side for x, z in o.footprint_m)]
            parts[(i, j)] = World(replace(world.options, terrain_size_m=side, grid_resolution=k + 1), x0, z0,
                                  world.heights_m[j * k: j * k + k + 1, i * k: i * k + k + 1].copy(),
                                  world.labels[j * k: j * k + k + 1, i * k: i * k + k + 1].copy(),
                                  world.water_level_m, inside)
    return parts


def synthesize_tiled(out_dir: Path, opts, count: int) -> tuple[World, dict[str, tuple[int, int]]]:
    """One world (SynthOptions: its whole side and grid) rendered as count x count
    scene folders, one per part, each framed on its own part (its camera places it),
    named part_A, part_B, ... in a seeded order unrelated to their positions.
    Returns the whole world and {folder name: (i, j)}."""
    world = make_world(opts)
    parts = split_world(world, count)
    order = np.random.default_rng(opts.seed + 7).permutation(len(parts))
    names = {}
    for n, ix in zip(order, sorted(parts, key=lambda ix: (ix[1], ix[0]))):
        name = f"part_{chr(ord('A') + int(n))}"
        render_scene(parts[ix], Path(out_dir) / name)
        names[name] = ix
    return world, names
