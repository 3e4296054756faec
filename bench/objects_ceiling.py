"""How well could the objects stage do on a case if the terrain stage were right?
Scores the objects of rugged cases compiled four ways (a bench, not the product:
the truth is put in by hand):

    .venv/bin/python bench/objects_ceiling.py --scenes DIR [--seeds 101 102]
        [--kinds noisy_affine] [--elevations 30 35] [--markdown FILE]

- compiled: the product as it is;
- truth affine: scene.json given the truth's affine parameters ("depth": {"scale":
  a, "offset": b} from ground_truth/truth.json's depth_model), so the calibration
  is exact and only the depth model's warp, blur and noise remain;
- truth heights: the compiled terrain's heights replaced by the truth heightmap
  (sampled at the compiled grid's vertices) before the objects stage, the
  objects' depth still the compiled one;
- truth heights + depth: also the basemap depth the objects read replaced by the
  truth's metric ground depth (ground_truth/depth_m.npy);
- ray on compiled / ray on truth heights: trees' feet (the row and column the
  product picks) placed where the view ray through them first meets the terrain
  (compiled, or the truth's), instead of at the foot's own depth.

Every variant is scored by synth.evaluate.evaluate_objects, the sweep's oracle. The
scenes in --scenes are read only; the truth-affine copies go to a temporary folder.
"""
from __future__ import annotations

import argparse
import contextlib
import json
import shutil
import sys
import tempfile
from dataclasses import replace
from pathlib import Path

import numpy as np


@contextlib.contextmanager
def _patched(module, name: str, value):
    old = getattr(module, name)
    setattr(module, name, value)
    try:
        yield
    finally:
        setattr(module, name, old)


def _truth_heights(scene: Path):
    """The truth heightmap as a function of world (x, z) arrays, meters."""
    from scipy.interpolate import RegularGridInterpolator

    truth = json.loads((scene / "ground_truth" / "truth.json").read_text())
    hm = np.load(scene / "ground_truth" / "heightmap.npy")
    x0, z0, size = truth["extent_m"]
    n = hm.shape[0]
    f = RegularGridInterpolator((z0 + np.arange(n) / (n - 1) * size, x0 + np.arange(n) / (n - 1) * size), hm,
                                bounds_error=False, fill_value=None)
    return lambda x, z: f(np.stack([np.ravel(z), np.ravel(x)], -1)).reshape(np.shape(x))


def _terrain_hook(scene: Path, with_depth: bool):
    heights = _truth_heights(scene)
    depth = np.load(scene / "ground_truth" / "depth_m.npy").astype(np.float64)

    def hook(terrain):
        xs, zs = terrain.grid.vertex_xz()
        out = replace(terrain, heights_m=heights(xs, zs))
        if with_depth:
            out = replace(out, depth_m=np.where(np.isfinite(terrain.depth_m), depth, np.nan))
        return out
    return hook


def _ray_depth(cam, ground, col: float, row: float, near_m: float, reach_m: float = 80.0, step_m: float = 0.2):
    """Depth (m) where the view ray through image (col, row) first meets `ground`,
    searched within reach_m of near_m; None where it starts below or never meets it."""
    ds = np.arange(near_m - reach_m, near_m + reach_m, step_m)
    p = cam.unproject(np.full(ds.shape, col), np.full(ds.shape, row), ds)
    above = p[:, 1] - ground(p[:, 0], p[:, 2])
    below = np.flatnonzero(above <= 0)
    if not len(below) or below[0] == 0:
        return None
    k = below[0]
    return float(ds[k - 1] + above[k - 1] / (above[k - 1] - above[k]) * step_m)


def _ray_trees(estimate_tree):
    def estimate(mask, depth_m, cam, ground, origin=(0, 0), **options):
        e = estimate_tree(mask, depth_m, cam, ground, origin, **options)
        if e is None:
            return e
        rows, cols = np.nonzero(mask)
        row = rows.min() - 0.5 + e.foot_below_top_rows + origin[0]
        col = float((cols + origin[1]).mean())
        d = _ray_depth(cam, ground, col, row, float(cam.project(np.array(e.base_m)[None])[2][0]))
        if d is None:
            return e
        p = cam.unproject(np.array([col]), np.array([row]), np.array([d]))[0]
        return replace(e, base_m=(float(p[0]), float(ground(np.array([p[0]]), np.array([p[2]]))[0]), float(p[2])))
    return estimate


def _score(scene: Path, truth_scene: Path, hook=None, ray: bool = False) -> dict:
    import sketch2scene.objects.compile as objects_compile
    import sketch2scene.pipeline as pipeline
    from sketch2scene.synth.evaluate import evaluate_objects, load_truth

    compile_terrain = pipeline.compile_terrain
    stack = contextlib.ExitStack()
    with stack:
        if hook is not None:
            stack.enter_context(_patched(pipeline, "compile_terrain", lambda *a: hook(compile_terrain(*a))))
        if ray:
            stack.enter_context(_patched(objects_compile, "estimate_tree", _ray_trees(objects_compile.estimate_tree)))
        result = pipeline.compile_folder(scene)
    return evaluate_objects(result.bundle, load_truth(truth_scene))


def run_case(scene: Path, tmp: Path):
    """(variant, evaluate_objects' figures) of each variant, in turn."""
    doc = json.loads((scene / "scene.json").read_text())
    model = json.loads((scene / "ground_truth" / "truth.json").read_text())["depth_model"]
    yield "compiled", _score(scene, scene)
    if "a" in model:
        copy = tmp / scene.name
        shutil.copytree(scene, copy)
        doc["depth"].update(scale=model["a"], offset=model["b"])
        (copy / "scene.json").write_text(json.dumps(doc, indent=2))
        yield "truth affine", _score(copy, scene)
    yield "truth heights", _score(scene, scene, _terrain_hook(scene, False))
    yield "truth heights + depth", _score(scene, scene, _terrain_hook(scene, True))
    yield "ray on compiled", _score(scene, scene, ray=True)
    yield "ray on truth heights", _score(scene, scene, _terrain_hook(scene, False), ray=True)


def main(argv: list[str] | None = None) -> int:
    from rugged_objects import add_case_filters, case_scene, selected_cases

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_case_filters(ap, ["noisy_affine"])
    ap.add_argument("--scenes", type=Path, required=True, help="folder of rendered scenes (a missing one is rendered there)")
    ap.add_argument("--markdown", type=Path, default=None, help="write the table here too")
    args = ap.parse_args(argv)
    cases = selected_cases(args)
    lines = ["| case | variant | building IoU | building position m | tree recall (trees) |", "|---|---|---|---|---|"]
    with tempfile.TemporaryDirectory() as tmp:
        for case in cases:
            name, scene = case_scene(case, args.scenes)
            for variant, r in run_case(scene, Path(tmp)):
                line = (f"| {name} | {variant} | {r['footprint_iou_median']:.2f} | {r['position_error_m_median']:.2f} | "
                        f"{r['tree_recall']:.2f} ({r['trees_visible']}) |")
                lines.append(line)
                print(line, flush=True)
    table = "\n".join(lines) + "\n"
    if args.markdown:
        args.markdown.write_text(table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
