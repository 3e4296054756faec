"""Messy sketches (synth/messy.py) read and built, scored against their truth: a
markdown table per style and view, the issue's targets marked (! = missed).

    .venv/bin/python bench/messy_sketches.py [--seeds 1 2] [--grid 513] [--bundle]

World level by default (the world `sketch2scene sketch` builds from its reading, as
it goes to the compiler); --bundle also compiles the top view and scores the bundle
(water bodies, road texels, building footprints, tree crowns). `ceiling` is what a
perfect reading (the truth itself) gets through the same builder and grid.
Results: bench/results/messy-sketches.json.
"""
from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np

from sketch2scene.synth.messy import CATEGORIES, STYLES, TARGETS, draw_messy, meets, score_world

KEYS = ("water_iou", "road_iou", "building_recall", "building_precision", "extra_bridges", "forest_cover")


def score_reading(path: str, truth, view: str, grid: int, seed: int) -> dict:
    """Read the sketch file and build its world as `sketch2scene sketch` does (no
    render, no compile), then score that world against the truth; `*_ceiling`: the
    same for the world built from the truth itself (a perfect reading), what the
    builder and the grid allow."""
    from sketch2scene.defaults import SketchOptions
    from sketch2scene.sketch.build import sketch_world
    from sketch2scene.sketch.files import Sketch, load_sketch

    opts = SketchOptions(view=view, grid_resolution=grid, seed=seed, deskew="page_quad" in truth.notes)
    sketch = load_sketch(Path(path), opts)
    _, built = sketch_world(sketch, opts)
    out = score_world(built.world, truth, view, sketch.shape, [w.code for w in sketch.warnings + built.warnings])
    page = truth if sketch.shape == truth.masks["water"].shape else truth.resized(sketch.shape)
    _, perfect = sketch_world(Sketch(str(path), list(CATEGORIES), page.stacked(), ""), opts)
    best = score_world(perfect.world, truth, view, sketch.shape)
    for key in ("water_iou", "road_iou", "forest_cover", "tree_iou"):
        out[f"{key}_ceiling"] = best[key]
    return out


def score_bundle(path: str, truth, grid: int, seed: int) -> dict:
    """The bundle of the top view against the truth."""
    from sketch2scene.defaults import SketchOptions
    from sketch2scene.sketch.build import compile_sketch
    from sketch2scene.sketch.fidelity import bundle_masks
    from sketch2scene.sketch.files import Sketch, load_sketch
    from sketch2scene.sketch.warp import warp_to_ground

    opts = SketchOptions(view="top", grid_resolution=grid, seed=seed, deskew="page_quad" in truth.notes)
    sketch = load_sketch(Path(path), opts)
    if sketch.shape != truth.masks["water"].shape:  # a deskewed photo: the page at the size it was read
        truth = truth.resized(sketch.shape)
    result = compile_sketch(sketch, opts)
    got = bundle_masks(result.compile.bundle, result.layout)
    names = list(CATEGORIES)
    t = warp_to_ground(Sketch(path, names, np.stack([truth.masks[c] for c in names]), ""), opts)
    t_road = t.mask("road") & ~t.mask("water") & ~t.mask("bridge")

    def iou(a, b):
        u = (a | b).sum()
        return float((a & b).sum() / u) if u else 1.0

    bridges = sum(p.category == "bridge" for p in result.compile.bundle.prefabs)
    return {"water_iou": iou(got["water"], t.mask("water")), "road_iou": iou(got["road"], t_road),
            "building_iou": iou(got["building"], t.mask("building")), "extra_bridges": max(0, bridges - truth.bridges),
            "forest_cover": float(got["tree"][t.mask("tree")].mean()),
            "reported_iou": {k: v["iou"] for k, v in result.fidelity.items()},
            "warnings": sorted({w.code for w in result.warnings if w.code.startswith("S2S-W12")})}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--grid", type=int, default=513)
    ap.add_argument("--views", nargs="+", default=["top", "iso"])
    ap.add_argument("--styles", nargs="+", default=list(STYLES))
    ap.add_argument("--bundle", action="store_true", help="also compile the top view and score the bundle")
    ap.add_argument("--out", default=str(Path(__file__).parent / "results" / "messy-sketches-2026-12-17.json"))
    args = ap.parse_args(argv)
    rows, bundles = [], []
    print(f"targets: {TARGETS} (road: or within 10% of the ceiling)")
    print("| style | view | seeds | water IoU | road IoU (ceiling) | bldg recall | bldg precision | extra bridges "
          "| forest cover | warnings | s/case |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for style in args.styles:
            truths = {seed: draw_messy(style, seed) for seed in args.seeds}
            paths = {seed: truths[seed].save(Path(tmp) / f"{style}-{seed}") for seed in args.seeds}
            for view in args.views:
                t0 = time.perf_counter()
                scores = [score_reading(paths[s], truths[s], view, args.grid, seed=s) for s in args.seeds]
                dt = (time.perf_counter() - t0) / len(scores)
                ok = [meets(s) for s in scores]
                worst = {k: (max if k == "extra_bridges" else min)(s[k] for s in scores) for k in KEYS}
                ceiling = min(s["road_iou_ceiling"] for s in scores)
                missed = {k for o in ok for k, v in o.items() if not v}
                cells = [f"{worst[k]:.2f}{'!' if k in missed else ''}" if k != "extra_bridges"
                         else f"{worst[k]}{'!' if k in missed else ''}" for k in KEYS]
                cells[1] = f"{cells[1]} ({ceiling:.2f})"
                warns = sorted({w for s in scores for w in s["warnings"]})
                print(f"| {style} | {view} | {len(scores)} | " + " | ".join(cells) + f" | {' '.join(warns) or '-'} | {dt:.1f} |",
                      flush=True)
                rows.append({"style": style, "view": view, "seeds": args.seeds, "scores": scores, "meets": ok})
            if args.bundle:
                for seed in args.seeds:
                    bundles.append({"style": style, "seed": seed, **score_bundle(paths[seed], truths[seed], args.grid, seed)})
    if bundles:
        print("\nbundle, top view (against the truth; `reported` = the tool's own layout fidelity):")
        print("| style | seed | water IoU | road IoU | building IoU | extra bridges | forest cover | reported water / road |")
        print("|---|---|---|---|---|---|---|---|")
        for b in bundles:
            rep = b["reported_iou"]
            print(f"| {b['style']} | {b['seed']} | {b['water_iou']:.2f} | {b['road_iou']:.2f} | {b['building_iou']:.2f} "
                  f"| {b['extra_bridges']} | {b['forest_cover']:.2f} | {rep.get('water', 0):.2f} / {rep.get('road', 0):.2f} |")
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({"grid": args.grid, "rows": rows, "bundles": bundles}, indent=1, default=float) + "\n")
    print(f"\nwrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
