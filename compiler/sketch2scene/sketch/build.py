"""Sketch -> bundle: decode, warp to the ground, build a world that follows the
sketch, render it as the concept image a diffusion model would have drawn, and
compile that scene with the normal compiler. Layout fidelity is measured on the
result, so every bundle reports how well it follows its sketch."""
from __future__ import annotations

import tempfile
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Callable

import numpy as np

from ..bundle.codecs import png_bytes
from ..defaults import CompileOptions, SketchOptions
from ..errors import Problem
from ..previews.maps import PREVIEW_PNG_LEVEL
from .files import Sketch
from .fidelity import bundle_masks, drawing_fidelity, fidelity_picture, layout_fidelity
from .legend import paint_masks
from .warp import GroundLayout, warp_to_ground
from .world import WATER_LEVEL_M, SketchWorld, build_world

if TYPE_CHECKING:  # the pipeline imports the whole compiler; load it only when building
    from ..pipeline import CompileResult


@dataclass
class SketchResult:
    compile: CompileResult
    layout: GroundLayout
    world: SketchWorld
    concept_srgb: np.ndarray  # uint8 (H, W, 3): the built world seen by the sketch's camera
    fidelity: dict[str, dict]
    warnings: list[Problem] = field(default_factory=list)
    timings_s: dict[str, float] = field(default_factory=dict)


def compile_sketch(sketch: Sketch, opts: SketchOptions, compile_opts: CompileOptions | None = None,
                   scene_dir: Path | None = None, on_stage: Callable[[str], None] | None = None) -> SketchResult:
    """The bundle model of a sketch (nothing is written but the intermediate scene
    folder, in scene_dir or a temporary folder removed afterwards)."""
    from ..pipeline import compile_folder
    from ..synth.render import render_scene, render_view

    stage = on_stage or (lambda name: None)
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    stage("layout")
    layout = warp_to_ground(sketch, opts, water_level_m=WATER_LEVEL_M)
    built = build_world(layout, opts)
    for _ in range(opts.iso_warp_passes if opts.view == "iso" else 0):  # warp again over the relief just built
        layout = warp_to_ground(sketch, opts, built.world.heights_m, built.world.water_level_m)
        built = build_world(layout, opts)
    timings["layout"] = time.perf_counter() - t0
    warnings = list(built.warnings)
    warnings += sketch.warnings
    t0 = time.perf_counter()
    stage("render")
    with tempfile.TemporaryDirectory(prefix="s2s-sketch-") as tmp:
        folder = Path(scene_dir) if scene_dir else Path(tmp) / "scene"
        render_scene(built.world, folder, prompt=opts.prompt or f"{built.style.name} scene from a sketch")
        if layout.camera is not None:
            cam = layout.camera
            concept = render_view(built.world, opts.azimuth_deg, opts.elevation_deg, cam.pixel_size_m, cam.center_m,
                                  cam.width_px, cam.height_px)
        else:
            from PIL import Image

            concept = np.asarray(Image.open(folder / "image.png").convert("RGB"))
        timings["render"] = time.perf_counter() - t0
        compile_opts = replace(compile_opts or CompileOptions(), seed=opts.seed)
        inputs = {"sketch, as read": paint_masks(sketch.categories, sketch.masks), "concept image (built world)": concept}
        result = compile_folder(folder, compile_opts, preview_inputs=inputs, preview_camera=layout.camera,
                                on_stage=on_stage)
    bundle = result.bundle
    got = bundle_masks(bundle, layout)
    fidelity = layout_fidelity(built.intent, got, layout)
    drawing, drawing_warnings = drawing_fidelity(sketch, layout, got, sum(p.category == "bridge" for p in bundle.prefabs),
                                                 built.invented)
    warnings += drawing_warnings
    bundle.blobs["previews/layout-fidelity.png"] = png_bytes(fidelity_picture(built.intent, got, layout), "RGB", PREVIEW_PNG_LEVEL)
    bundle.report["sketch"] = {
        "path": Path(sketch.path).name, "sha256": sketch.sha256, "categories": sketch.categories,
        "view": opts.view, "style": built.style.name, "prompt": opts.prompt, "seed": opts.seed,
        "terrain_size_m": opts.terrain_size_m, "invented": built.invented, "built": built.counts,
        "layout_fidelity_iou": fidelity, "reading": sketch.reading, "drawing_fidelity": drawing,
    }
    extra = [w.as_dict() for w in warnings]
    bundle.report["warnings"] = extra + bundle.report.get("warnings", [])
    bundle.report.setdefault("counts", {})["warnings"] = len(bundle.report["warnings"])
    return SketchResult(result, layout, built, concept, fidelity, warnings + result.warnings,
                        {**timings, **result.timings_s})
