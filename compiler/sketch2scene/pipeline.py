"""The compiler, top to bottom: load scene -> terrain -> objects -> bundle model
-> previews. Writers are called by the caller (CLI) on the returned model."""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

from . import __version__
from .bundle.model import Bundle
from .defaults import CompileOptions
from .assets.catalog import load_asset_catalog
from .errors import Problem, S2SError
from .objects.categories import load_category_map
from .objects.compile import ObjectsResult, compile_objects
from .export.previews import previews
from .scene.loader import Scene, load_scene
from .terrain.compile import TerrainResult, compile_terrain
from .textures.catalog import default_library, load_catalog


@dataclass
class CompileResult:
    """A compile's bundle model and what its stages produced on the way (the
    terrain's grid and heights, the objects' fits), with every warning and the
    seconds per stage."""

    bundle: Bundle
    terrain: TerrainResult
    objects: ObjectsResult
    warnings: list[Problem] = field(default_factory=list)
    timings_s: dict[str, float] = field(default_factory=dict)


# Warnings that say an estimate of the terrain is weak: errors with --strict.
WEAK_ESTIMATES = ("S2S-W102", "S2S-W105", "S2S-W107")


def compile_scene(scene: Scene, options: CompileOptions | None = None,
                  preview_inputs: dict | None = None, preview_camera=None,
                  on_stage=None) -> CompileResult:
    """Compile a loaded scene into the bundle model (nothing is written).
    preview_inputs: captioned pictures for the contact sheet (default: the scene's image);
    preview_camera: the render preview's camera (default: the scene's)."""
    options = options or CompileOptions()
    stage = on_stage or (lambda name: None)
    timings: dict[str, float] = {}
    stage("terrain")
    t0 = time.perf_counter()
    tiles = load_catalog(Path(options.textures_catalog)) if options.textures_catalog else default_library()
    timings["textures"] = time.perf_counter() - t0
    terrain = compile_terrain(scene, tiles, options.terrain)
    timings.update(terrain.timings_s)
    warnings = list(scene.key_warnings) + list(terrain.warnings)
    weak = [w for w in warnings if w.code in WEAK_ESTIMATES]
    if weak and options.strict:
        raise S2SError([Problem("S2S-E116", f"--strict: {w.message}", file=w.file, pointer=w.pointer, actual=w.actual,
                                expected=w.expected) for w in weak])
    if scene.instance_problems:
        if options.strict:
            raise S2SError(scene.instance_problems)
        warnings += [Problem("S2S-W103", f"skipped: {p.message}", file=p.file, pointer=p.pointer, actual=p.actual)
                     for p in scene.instance_problems]
    overrides = load_category_map(Path(options.objects.categories_path)) if options.objects.categories_path else {}
    user_assets = load_asset_catalog(Path(options.objects.assets_catalog)) if options.objects.assets_catalog else []
    stage("objects")
    objects = compile_objects(scene, scene.instances, terrain, options.objects, overrides, user_assets)
    timings.update(objects.timings_s)
    warnings += objects.warnings
    stage("previews")
    t0 = time.perf_counter()
    cam = scene.camera
    scene_report = {"width_px": cam.width_px, "height_px": cam.height_px, "classes": scene.classes,
                    "depth_kind": scene.depth_kind, "seed": options.seed if options.seed is not None else scene.seed,
                    "prompt": scene.prompt, "input_sha256": scene.input_sha256, "camera": camera_report(cam)}
    if preview_inputs is None:
        preview_inputs = {"input image": scene.reference if scene.reference is not None else scene.basemap}
    bundle = assemble_bundle(terrain, objects, scene_report, warnings, timings, preview_inputs, preview_camera)
    timings["bundle"] = time.perf_counter() - t0
    return CompileResult(bundle, terrain, objects, warnings, timings)


def camera_report(cam) -> dict:
    """The build report's record of an OrthoCamera (degrees, meters, rounded)."""
    return {"azimuth_deg": round(math.degrees(cam.azimuth_rad), 6), "elevation_deg": round(math.degrees(cam.elevation_rad), 6),
            "pixel_size_m": round(cam.pixel_size_m, 9), "center_m": [round(v, 6) for v in cam.center_m]}


def assemble_bundle(terrain: TerrainResult, objects: ObjectsResult, scene_report: dict, warnings: list[Problem],
                    timings: dict[str, float], preview_inputs: dict | None, preview_camera) -> Bundle:
    """The bundle model of a compiled terrain and its objects, with the build report
    (scene_report as its "scene", the stages so far, counts) and the previews."""
    report = {
        "scene": scene_report,
        "stages": list(timings) + ["bundle"],
        **terrain.report,
        "objects": objects.report,
        "warnings": [w.as_dict() for w in warnings],
    }
    bundle = Bundle(terrain=terrain.terrain, generator_version=__version__, water=terrain.water,
                    prefabs=objects.prefabs, trees=objects.trees, tree_prototypes=objects.tree_prototypes,
                    details=objects.details, assets=objects.assets,
                    blobs={**terrain.splat.blobs, **objects.blobs}, report=report)
    report["counts"] = {"prefabs": len(bundle.prefabs), "trees": len(bundle.trees), "detail_layers": len(bundle.details),
                        "water_bodies": len(bundle.water), "terrain_layers": len(bundle.terrain.layers),
                        "assets": len(bundle.assets), "warnings": len(warnings)}
    bundle.blobs.update(previews(bundle, preview_inputs, camera=preview_camera))
    return bundle


def compile_folder(scene_dir: Path, options: CompileOptions | None = None,
                   preview_inputs: dict | None = None, preview_camera=None, on_stage=None) -> CompileResult:
    """Load a scene folder (docs/scene-format.md) and compile it; nothing is written.

    Parameters
    ----------
    scene_dir : path
        The scene folder.
    options : CompileOptions, optional
        defaults.CompileOptions() when None.
    preview_inputs : dict, optional
        {caption: sRGB uint8 (H, W, 3)} pictures shown first on the contact sheet.
    preview_camera : OrthoCamera, optional
        The view of the previews' render (default: the scene's camera).
    on_stage : callable, optional
        Called with each stage's name as it starts (progress lines).

    Returns
    -------
    CompileResult

    Raises
    ------
    S2SError
        With every problem of the scene folder, each with its code and location.
    """
    if on_stage:
        on_stage("load")
    t0 = time.perf_counter()
    scene = load_scene(Path(scene_dir))
    load_s = time.perf_counter() - t0
    result = compile_scene(scene, options, preview_inputs, preview_camera, on_stage)
    result.timings_s = {"load": load_s, **result.timings_s}
    return result
