"""Objects on rugged synthetic ground, without the terrain baselines: a cheaper cut
of bench/rugged_sweep.py for the objects stage.

    .venv/bin/python bench/rugged_objects.py [--seeds 101 102] [--kinds metric affine]
        [--elevations 25 30] [--scenes DIR] [--markdown FILE]

Each case of synth.rugged.rugged_sweep_cases that the filters keep is rendered
(into --scenes, where an earlier run's scene is reused), compiled and scored with
synth.evaluate.evaluate_objects (the sweep's oracle: tree recall over the trees
of at least 20 visible pixels, a placed tree within 2 m). Beside the oracle's
figures (and the terrain's RMSE over land, relative to the true height range),
every placed tree is matched to its truth by instance id: the share
within 2 m and the median distance over all of them, so a change is seen on ~45
trees a case instead of the 5-12 the recall counts.
"""
from __future__ import annotations

import argparse
import json
import re
import sys
import tempfile
from pathlib import Path

import numpy as np


def case_scene(case: dict, scenes: Path) -> tuple[str, Path]:
    """A sweep case's name and its scene folder under `scenes`, rendered there (512 px)
    unless an earlier run left it (the generator gives the same bytes for a case)."""
    from sketch2scene.synth.render import synthesize
    from sketch2scene.synth.rugged import RuggedOptions

    name = "-".join(str(case[k]) for k in ("seed", "water", "elevation_deg", "depth_kind"))
    scene = scenes / name
    if not (scene / "scene.json").exists():
        synthesize(scene, RuggedOptions(size_px=512, **case))
    return name, scene


def run_case(case: dict, scenes: Path) -> dict:
    from sketch2scene.pipeline import compile_folder
    from sketch2scene.synth.evaluate import evaluate_objects, evaluate_terrain, load_truth

    name, scene = case_scene(case, scenes)
    truth = load_truth(scene)
    result = compile_folder(scene)
    bundle = result.bundle
    out = {"case": name, **evaluate_objects(bundle, truth), "terrain_rmse_rel": evaluate_terrain(bundle, truth)["rmse_rel"]}
    # Trees are placed in instance order, less those the stage reported and skipped.
    skipped = {m.group(1) for w in result.warnings for m in [re.match(r"instance (\S+) ", w.message)] if m}
    instances = json.loads((scene / "objects.json").read_text())["instances"]
    placed = [i["id"] for i in instances if i["category"] == "tree" and i["id"] not in skipped]
    if len(placed) != len(bundle.trees):
        raise SystemExit(f"{name}: {len(placed)} tree instances placed but {len(bundle.trees)} trees in the bundle")
    by_id = {str(o["id"]): o for o in truth["objects"]}
    dist = np.array([np.hypot(t.position_m[0] - by_id[i]["position_m"][0], t.position_m[2] - by_id[i]["position_m"][2])
                     for i, t in zip(placed, bundle.trees)])
    out.update(trees_placed=len(placed), trees_within_2m=float(np.mean(dist <= 2.0)) if len(dist) else float("nan"),
               tree_distance_m_median=float(np.median(dist)) if len(dist) else float("nan"),
               offset_method=bundle.report["calibration"].get("offset_method", "-"))
    return out


def markdown(rows: list[dict]) -> str:
    lines = ["| case | tree recall (trees) | placed trees within 2 m | median distance m | building IoU | building position m "
             "| terrain RMSE / range | offset from |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['case']} | {r['tree_recall']:.2f} ({r['trees_visible']}) | {r['trees_within_2m']:.2f} | "
                     f"{r['tree_distance_m_median']:.2f} | {r['footprint_iou_median']:.2f} | {r['position_error_m_median']:.2f} | "
                     f"{r['terrain_rmse_rel']:.4f} | {r['offset_method']} |")
    recall = [r["tree_recall"] for r in rows]
    lines += ["", f"Mean tree recall {np.mean(recall):.3f}; cases with recall >= 0.9: {sum(v >= 0.9 for v in recall)} of {len(rows)}; "
              f"placed trees within 2 m (mean over cases) {np.mean([r['trees_within_2m'] for r in rows]):.3f}."]
    return "\n".join(lines) + "\n"


def add_case_filters(ap: argparse.ArgumentParser, kinds: list[str]) -> None:
    """The --seeds, --kinds (default `kinds`) and --elevations options that pick sweep cases."""
    ap.add_argument("--seeds", type=int, nargs="+", default=[101, 102, 103, 104], help="worlds (101-112)")
    ap.add_argument("--kinds", nargs="+", default=kinds, help="depth kinds")
    ap.add_argument("--elevations", type=float, nargs="+", default=[25.0, 30.0, 35.0, 45.0], help="degrees")


def selected_cases(args: argparse.Namespace) -> list[dict]:
    """The sweep cases add_case_filters' options pick; exits when none does."""
    from sketch2scene.synth.rugged import rugged_sweep_cases

    cases = [c for c in rugged_sweep_cases()
             if c["seed"] in args.seeds and c["depth_kind"] in args.kinds and c["elevation_deg"] in args.elevations]
    if not cases:
        raise SystemExit("no case matches the filters")
    return cases


def main(argv: list[str] | None = None) -> int:

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_case_filters(ap, ["metric", "affine", "disparity", "noisy_affine"])
    ap.add_argument("--scenes", type=Path, default=None, help="folder for the rendered scenes (kept; default a temporary one)")
    ap.add_argument("--markdown", type=Path, default=None, help="write the table here too")
    args = ap.parse_args(argv)

    def progress(r: dict) -> None:
        print(f"{r['case']}: tree recall {r['tree_recall']:.2f} ({r['trees_visible']}), within 2 m {r['trees_within_2m']:.2f}, "
              f"IoU {r['footprint_iou_median']:.2f}, position {r['position_error_m_median']:.2f} m", flush=True)

    report(markdown(run_selected(args, run_case, progress)), args.markdown)
    return 0


def run_selected(args: argparse.Namespace, run_case, progress=None) -> list[dict]:
    """run_case(case, scenes) on each case add_case_filters' options pick, in
    args.scenes (kept) or a temporary folder; progress(row) after each."""
    cases = selected_cases(args)
    with tempfile.TemporaryDirectory() as tmp:
        scenes = args.scenes or Path(tmp)
        scenes.mkdir(parents=True, exist_ok=True)
        rows = []
        for case in cases:
            rows.append(run_case(case, scenes))
            if progress is not None:
                progress(rows[-1])
    return rows


def report(table: str, markdown_path: Path | None) -> None:
    """Print a markdown table, and write it to markdown_path where given."""
    print(table)
    if markdown_path:
        markdown_path.write_text(table)


if __name__ == "__main__":
    sys.exit(main())
