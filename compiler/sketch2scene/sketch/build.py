"""Sketch -> bundle: decode, warp to the ground, build a world that follows the
sketch, then compile it.

Two routes from the world to the bundle:
- direct (default): the world's exact heights, classes and water level go through
  the terrain's finishing stages and its objects become prefabs and trees
  (`sketch.direct`); the concept image is rendered once, for the previews;
- via image (`via_image`, the paper's route): the world is rendered as the concept
  image a diffusion model would have drawn, with depth, labels and instance masks,
  and that scene folder is compiled by the normal compiler.
Layout fidelity is measured on the result, so every bundle reports how well it
follows its sketch."""
from __future__ import annotations

import math
import tempfile
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Callable

import numpy as np

from ..bundle.codecs import png_bytes
from ..defaults import (CONCEPT_CELL_SLACK, CONCEPT_MIN_CELLS, CONCEPT_PREVIEW_PX, PREVIEW_PNG_LEVEL, CompileOptions,
                        SketchOptions)
from ..errors import Problem
from .files import Sketch
from .fidelity import bundle_masks, drawing_fidelity, fidelity_picture, layout_fidelity
from .legend import paint_masks
from .warp import GroundLayout, warp_to_ground
from .world import SketchWorld, build_relief, build_world, refine_heights, relief_pass_step

if TYPE_CHECKING:  # the pipeline imports the whole compiler; load it only when building
    from ..pipeline import CompileResult


@dataclass
class SketchResult:
    """What compile_sketch gives: the bundle model (compile.bundle), the ground
    layout and the world it was built from, the concept image of that world, the
    layout fidelity per role ({role: {"iou": float, ...}}), warnings and seconds per
    stage."""

    compile: CompileResult
    layout: GroundLayout
    world: SketchWorld
    concept_srgb: np.ndarray  # uint8 (H, W, 3): the built world seen by the sketch's camera
    fidelity: dict[str, dict]
    warnings: list[Problem] = field(default_factory=list)
    timings_s: dict[str, float] = field(default_factory=dict)


def sketch_world(sketch: Sketch, opts: SketchOptions, on_stage: Callable[[str], None] | None = None
                 ) -> tuple[GroundLayout, SketchWorld]:
    """The ground layout of a sketch and the world built on it. An iso sketch is
    warped again over the relief the previous layout gives (opts.iso_warp_passes
    times), its water strokes sampled at the water's surface level."""
    stage = on_stage or (lambda name: None)
    stage("layout")
    passes = opts.iso_warp_passes if opts.view == "iso" else 0
    if not passes:
        layout = warp_to_ground(sketch, opts, water_level_m=opts.water_level_m if opts.view == "iso" else None)
    else:  # the passes before the last on every k-th vertex: the same layout there
        k = relief_pass_step(opts.grid_resolution)
        coarse = replace(opts, grid_resolution=(opts.grid_resolution - 1) // k + 1)
        layout = warp_to_ground(sketch, coarse, water_level_m=opts.water_level_m)
        for n in range(passes):
            stage("relief")
            heights = build_relief(layout, opts, k)
            stage("layout")
            last = n == passes - 1
            layout = warp_to_ground(sketch, opts if last else coarse, refine_heights(heights, k) if last else heights,
                                    opts.water_level_m)
    stage("world")
    return layout, build_world(layout, opts)


def compile_sketch(sketch: Sketch, opts: SketchOptions, compile_opts: CompileOptions | None = None,
                   scene_dir: Path | None = None, on_stage: Callable[[str], None] | None = None) -> SketchResult:
    """The bundle model of a sketch, by the direct route or (opts.via_image) the image route.

    Parameters
    ----------
    sketch : Sketch
        The decoded sketch: bool masks (C, H, W) of its categories.
    opts : SketchOptions
        View, terrain size (m), grid, style, relief, seed, route.
    compile_opts : CompileOptions, optional
        The terrain and objects stages' options; its seed is replaced by opts.seed.
    scene_dir : path, optional
        Where to write the world's scene folder (the image route compiles that
        folder; the direct route writes it for inspection only). None: nowhere
        (the image route uses a temporary folder, removed afterwards).
    on_stage : callable, optional
        Called with each stage's name as it starts (progress lines).

    Returns
    -------
    SketchResult
        The bundle model (result.compile.bundle, nothing written), the layout and
        world, the concept image uint8 (H, W, 3), layout fidelity, warnings and
        seconds per stage.
    """
    stage = on_stage or (lambda name: None)
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    layout, built = sketch_world(sketch, opts, stage)
    timings["layout"] = time.perf_counter() - t0
    warnings = list(built.warnings)
    warnings += sketch.warnings
    compile_opts = replace(compile_opts or CompileOptions(), seed=opts.seed)
    prompt = opts.prompt or f"{built.style.name} scene from a sketch"
    route = _via_image if opts.via_image else _direct
    result, concept, route_timings = route(sketch, layout, built, prompt, compile_opts, scene_dir, on_stage)
    timings.update(route_timings)
    stage("fidelity")
    t0 = time.perf_counter()
    bundle = result.bundle
    got = bundle_masks(bundle, layout)
    fidelity = layout_fidelity(built.intent, got, layout)
    drawing, drawing_warnings = drawing_fidelity(sketch, layout, got, sum(p.category == "bridge" for p in bundle.prefabs),
                                                 built.invented)
    warnings += drawing_warnings
    bundle.blobs["previews/layout-fidelity.png"] = png_bytes(fidelity_picture(built.intent, got, layout), "RGB", PREVIEW_PNG_LEVEL)
    bundle.report["sketch"] = {
        "path": Path(sketch.path).name, "sha256": sketch.sha256, "categories": sketch.categories,
        "view": opts.view, "style": built.style.name, "style_source": built.style_source, "prompt": opts.prompt, "seed": opts.seed,
        "terrain_size_m": opts.terrain_size_m, "invented": built.invented, "built": built.counts,
        "layout_fidelity_iou": fidelity, "reading": sketch.reading, "drawing_fidelity": drawing,
        "route": "via-image" if opts.via_image else "direct",
    }
    extra = [w.as_dict() for w in warnings]
    bundle.report["warnings"] = extra + bundle.report.get("warnings", [])
    bundle.report.setdefault("counts", {})["warnings"] = len(bundle.report["warnings"])
    timings["fidelity"] = time.perf_counter() - t0
    return SketchResult(result, layout, built, concept, fidelity, warnings + result.warnings,
                        {**timings, **result.timings_s})


def _concept(built: SketchWorld, layout: GroundLayout, max_px: int | None = None) -> np.ndarray:
    """The world seen by the sketch's camera (iso), or framed whole (top view).
    max_px: the largest side to render (a preview: the same view, wider pixels,
    the terrain drawn from as many grid vertices as the pixels resolve)."""
    from ..world.render import View, frame_view, render_image

    cam = layout.camera
    world = built.world
    if cam is None:
        v = frame_view(world)
        view = View(v.azimuth_deg, v.elevation_deg, v.pixel_size_m, v.center_m, v.width_px, v.height_px)
    else:
        view = View(math.degrees(cam.azimuth_rad), math.degrees(cam.elevation_rad), cam.pixel_size_m,
                    tuple(float(x) for x in cam.center_m), cam.width_px, cam.height_px)
    if max_px is None:
        return render_image(world, view)
    if max(view.width_px, view.height_px) > max_px:
        k = max(view.width_px, view.height_px) / max_px
        w, h = max(1, int(round(view.width_px / k))), max(1, int(round(view.height_px / k)))
        view = View(view.azimuth_deg, view.elevation_deg, view.pixel_size_m * view.width_px / w, view.center_m, w, h)
    # Terrain vertices about as dense as the pixels, or at least CONCEPT_MIN_CELLS a
    # side (a power of two dividing the grid): the relief is smooth at that scale, and
    # the classes still come from every vertex.
    cells, step = world.heights_m.shape[0] - 1, 1
    while cells % (2 * step) == 0 and (2 * step * world.cell_m <= CONCEPT_CELL_SLACK * view.pixel_size_m
                                       or cells // (2 * step) >= CONCEPT_MIN_CELLS):
        step *= 2
    return render_image(world, view, step)


def _via_image(sketch, layout, built, prompt, compile_opts, scene_dir, on_stage):
    from ..pipeline import compile_folder
    from ..world.render import write_scene

    stage = on_stage or (lambda name: None)
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    stage("render")
    with tempfile.TemporaryDirectory(prefix="s2s-sketch-") as tmp:
        folder = Path(scene_dir) if scene_dir else Path(tmp) / "scene"
        write_scene(built.world, folder, prompt)
        if layout.camera is not None:
            concept = _concept(built, layout)
        else:
            from PIL import Image

            concept = np.asarray(Image.open(folder / "image.png").convert("RGB"))
        timings["render"] = time.perf_counter() - t0
        inputs = {"sketch, as read": paint_masks(sketch.categories, sketch.masks), "concept image (built world)": concept}
        result = compile_folder(folder, compile_opts, preview_inputs=inputs, preview_camera=layout.camera,
                                on_stage=on_stage)
    return result, concept, timings


def _direct(sketch, layout, built, prompt, compile_opts, scene_dir, on_stage):
    from .direct import compile_world

    stage = on_stage or (lambda name: None)
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    stage("render")
    if scene_dir is not None:  # the scene folder the image route would compile, for inspection
        from ..world.render import write_scene

        write_scene(built.world, Path(scene_dir), prompt)
    concept = _concept(built, layout, CONCEPT_PREVIEW_PX)
    timings["render"] = time.perf_counter() - t0
    inputs = {"sketch, as read": paint_masks(sketch.categories, sketch.masks), "concept image (built world)": concept}
    result = compile_world(built.world, prompt, compile_opts, preview_inputs=inputs, preview_camera=layout.camera,
                           on_stage=on_stage)
    return result, concept, timings
