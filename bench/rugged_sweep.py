"""Terrain and object accuracy on rugged synthetic ground, for `make bench`:

    .venv/bin/python bench/rugged_sweep.py [--worlds N] [--workers N] [--no-poisson] [--scenes DIR]
        [--poisson-kinds KIND ...] [--poisson-elevations DEG ...] [--from-json FILE]

The sweep of synth.rugged.rugged_sweep_cases (12 rugged worlds x elevations 25, 30,
35, 45 x depth metric, affine, disparity, noisy affine, noisy disparity; 512 px). Each case is
rendered, compiled and compared with its truth; the baselines (scipy griddata and,
with Open3D, the paper's Poisson route at depth 9) reconstruct the heightmap from the
same calibrated points on the same grid, so only the heightfield method differs.
Poisson costs minutes a case on two cores, so by default it runs on the metric cases at
30 deg only (12 cases); --poisson-kinds and --poisson-elevations widen it. A case
without it is judged against griddata alone, and the table says on which cases it ran.
Writes bench/results/rugged-<date>.json and docs/benchmarks-rugged.md.

Targets per case (issue): whole-terrain RMSE at most the best baseline's; affine and
disparity within 10% of the metric compile's RMSE; scale within 3%; extent within
2%; objects: footprint IoU median >= 0.8 (0.7 for rotated buildings at 30 deg and
below), position <= 1 m, tree recall >= 0.9. Reported beside them: the neighbour
steps' 99.9th percentile and the hidden ground's streaks along the lines of sight
(synth.evaluate.evaluate_surface), each against the truth's on the same cells.
"""
from __future__ import annotations

import argparse
import datetime
import importlib.util
import json
import multiprocessing
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))

from sketch2scene.synth.rugged import SWEEP_DEPTH_KINDS  # noqa: E402  (starts no threads the spawned workers could inherit)


def run_case(case: dict, tmp: str, poisson: bool, scenes: str | None = None) -> dict:
    from baselines import griddata_linear
    from baselines import poisson as poisson_heights
    from sketch2scene.errors import S2SError
    from sketch2scene.pipeline import compile_folder
    from sketch2scene.scene.loader import load_scene
    from sketch2scene.synth.evaluate import _gt_sampler, evaluate_objects, evaluate_surface, evaluate_terrain, load_truth
    from sketch2scene.synth.render import synthesize
    from sketch2scene.synth.rugged import RuggedOptions

    name = "-".join(str(case[k]) for k in ("seed", "water", "elevation_deg", "depth_kind"))
    scene_dir = Path(scenes or tmp) / name
    if scenes is None or not (scene_dir / "scene.json").exists():  # the generator gives the same bytes for a case
        synthesize(scene_dir, RuggedOptions(size_px=512, **case))
    truth = load_truth(scene_dir)
    out: dict = {"case": name, **case}
    try:
        result = compile_folder(scene_dir)
    except S2SError as exc:
        out["refused"] = str(exc)
        return out
    bundle = result.bundle
    out.update(evaluate_terrain(bundle, truth, result.terrain.visible))
    out.update(evaluate_surface(bundle, truth, azimuth_deg=case["azimuth_deg"]))
    out["objects"] = evaluate_objects(bundle, truth)
    cal = bundle.report["calibration"]
    model = json.loads((scene_dir / "ground_truth" / "truth.json").read_text()).get("depth_model") or {}
    out["calibration"] = {k: cal[k] for k in ("method", "scale", "scale_rel_sigma")}
    true_depth = scene_dir / "ground_truth" / "depth_m.npy"
    if "offset_sigma_m" in cal and true_depth.exists():
        # The offset's error: how far the calibrated depth sits from the true one
        # along the view (the median over terrain pixels; a scale error adds a tilt).
        diff = result.terrain.depth_m - np.load(true_depth)
        out["calibration"].update(offset_method=cal["offset_method"], offset_sigma_m=cal["offset_sigma_m"],
                                  offset_error_m=float(np.nanmedian(diff)))
    if case["depth_kind"] in ("affine", "noisy_affine") and "a" in model:
        out["scale_error_rel"] = cal["scale"] / model["a"] - 1
    elif case["depth_kind"] in ("disparity", "noisy_disparity") and "A" in model:
        out["scale_error_rel"] = cal["scale"] / model["A"] - 1
    size = truth["extent_m"][2]
    out["extent_error_rel"] = float(max(abs(bundle.terrain.size_m[0] - size), abs(bundle.terrain.size_m[2] - size)) / size)

    # Baselines on the same calibrated points and grid, scored on the same land cells.
    grid, depth, cam = result.terrain.grid, result.terrain.depth_m, load_scene(scene_dir).camera
    rows, cols = np.nonzero(np.isfinite(depth))
    pts = cam.unproject(cols, rows, depth[rows, cols])
    height, label = _gt_sampler(truth)
    xs, zs = grid.vertex_xz()
    gt = height(xs, zs)
    land = label(xs, zs) != truth["classes"].index("water")
    h_range = float(np.ptp(truth["heights"]))
    ours = result.terrain.heights_m
    hidden = ~result.terrain.visible & land
    methods = {"griddata": griddata_linear(pts, grid)}
    if poisson:
        colors = np.full((len(pts), 3), 0.5)
        methods["poisson9"] = poisson_heights(pts, colors, grid, cam, 9)
    out["baselines"] = {}
    for m, h in methods.items():
        covered = np.isfinite(h) & land
        err_b, err_o = h[covered] - gt[covered], ours[covered] - gt[covered]
        hid = covered & hidden
        out["baselines"][m] = {
            "coverage": float(covered.sum() / land.sum()),
            "rmse_rel": float(np.sqrt(np.mean(err_b ** 2)) / h_range),
            "ours_rmse_rel_same_cells": float(np.sqrt(np.mean(err_o ** 2)) / h_range),
            "hidden_rmse_rel": float(np.sqrt(np.mean((h[hid] - gt[hid]) ** 2)) / h_range) if hid.any() else None,
            "ours_hidden_rmse_rel": float(np.sqrt(np.mean((ours[hid] - gt[hid]) ** 2)) / h_range) if hid.any() else None,
        }
    out["hidden_fraction"] = float(hidden.sum() / land.sum())
    return out


# Each target's name in "fails" and the cases it applies to.
TARGETS = [
    ("rmse>baseline", lambda r: True),
    ("rmse>1.1*metric", lambda r: r["depth_kind"] in ("affine", "disparity")),
    # A disparity's A trades with its shift: its error is no scale error.
    ("scale", lambda r: "scale_error_rel" in r and r["depth_kind"] not in ("disparity", "noisy_disparity")),
    ("extent", lambda r: True),
    ("footprint_iou", lambda r: bool(r["objects"]["buildings"])),
    ("position", lambda r: bool(r["objects"]["buildings"])),
    ("tree_recall", lambda r: bool(r["objects"]["trees_visible"])),
]


def verdicts(rows: list[dict]) -> None:
    """Per-case pass/fail of the targets, in place (key "fails")."""
    metric = {(r["seed"], r["elevation_deg"]): r for r in rows if r["depth_kind"] == "metric" and "rmse_rel" in r}
    for r in rows:
        fails = []
        if "refused" in r:
            r["fails"] = ["refused"]
            continue
        best = min(b["rmse_rel"] for b in r["baselines"].values())
        ours_same = min(b["ours_rmse_rel_same_cells"] for b in r["baselines"].values())
        if ours_same > best:
            fails.append("rmse>baseline")
        m = metric.get((r["seed"], r["elevation_deg"]))
        if r["depth_kind"] in ("affine", "disparity") and m and r["rmse_rel"] > 1.10 * m["rmse_rel"]:
            fails.append("rmse>1.1*metric")
        if "scale_error_rel" in r and r["depth_kind"] not in ("disparity", "noisy_disparity") and abs(r["scale_error_rel"]) > 0.03:
            fails.append("scale")
        if r["extent_error_rel"] > 0.02:
            fails.append("extent")
        o = r["objects"]
        iou_min = 0.7 if r["elevation_deg"] <= 30 else 0.8
        if o["buildings"] and o["footprint_iou_median"] < iou_min:
            fails.append("footprint_iou")
        if o["buildings"] and o["position_error_m_median"] > 1.0:
            fails.append("position")
        if o["trees_visible"] and o["tree_recall"] < 0.9:
            fails.append("tree_recall")
        r["fails"] = fails


def markdown(rows: list[dict], when: str) -> str:
    lines = [f"# Rugged terrain sweep ({when})", "",
             "`.venv/bin/python bench/rugged_sweep.py` (part of `make bench`): rugged synthetic worlds "
             "(synth.rugged) at 512 px, compiled and compared with their truth. RMSE is relative to the true "
             "height range, over land; the baselines reconstruct from the same calibrated points on the same grid, "
             "and ours is scored on the cells each baseline covers.", "",
             "| case | hidden | ours RMSE | griddata | poisson9 | ours hidden / griddata hidden | scale err | extent err "
             "| steps p99.9 ratio | streaks | IoU | pos m | bldg >2 m | tree recall | fails |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if "refused" in r:
            lines.append(f"| {r['case']} | | refused: {r['refused'][:80]} | | | | | | | | | | | | refused |")
            continue
        b = r["baselines"]
        g = b["griddata"]
        p = b.get("poisson9")
        o = r["objects"]
        hid = (f"{g['ours_hidden_rmse_rel']:.4f} / {g['hidden_rmse_rel']:.4f}" if g["hidden_rmse_rel"] is not None else "-")
        poisson = f"{p['rmse_rel']:.4f}" if p else "-"
        streaks = f"{r['streak_ratio']:.2f}" if "streak_ratio" in r else "-"
        off = f"{o['buildings_off_2m']} of {o['buildings']}" if "buildings_off_2m" in o else "-"
        lines.append(f"| {r['case']} | {r['hidden_fraction']:.2f} | {r['rmse_rel']:.4f} | {g['rmse_rel']:.4f} | {poisson} | "
                     f"{hid} | {r.get('scale_error_rel', 0):+.3f} | {r['extent_error_rel']:.3f} | {r['step_p999_ratio']:.2f} | "
                     f"{streaks} | {o['footprint_iou_median']:.2f} | {o['position_error_m_median']:.2f} | {off} | {o['tree_recall']:.2f} | "
                     f"{', '.join(r['fails']) or 'ok'} |")
    ok = sum(not r["fails"] for r in rows)
    kinds = sorted({r["depth_kind"] for r in rows}, key=SWEEP_DEPTH_KINDS.index)
    per_kind = ", ".join(f"{k} {sum(not r['fails'] for r in rows if r['depth_kind'] == k)} of "
                         f"{sum(r['depth_kind'] == k for r in rows)}" for k in kinds)
    lines += ["", f"Cases meeting every target: {ok} of {len(rows)} ({per_kind})."]
    with_poisson = [r for r in rows if "poisson9" in r.get("baselines", {})]
    if with_poisson:
        below = [r["case"] for r in with_poisson if r["baselines"]["poisson9"]["rmse_rel"] < r["baselines"]["griddata"]["rmse_rel"]]
        lines.append(f"Poisson (depth 9) ran on {len(with_poisson)} cases; it beat griddata in {len(below)} of them"
                     + (f" ({', '.join(below)})" if below else "") + ". The other cases are judged against griddata alone.")
    else:
        lines.append("Poisson did not run: every case is judged against griddata alone.")
    met = []
    for target, applies in TARGETS:
        cases = [r for r in rows if "refused" not in r and applies(r)]
        met.append(f"{target} {sum(target not in r['fails'] for r in cases)} of {len(cases)}")
    lines.append("Cases meeting each target (of those it applies to): " + ", ".join(met) + ".")
    by = {}
    for r in rows:
        for f in r["fails"]:
            by[f] = by.get(f, 0) + 1
    if by:
        lines.append("Failed targets (cases): " + ", ".join(f"{k} {v}" for k, v in sorted(by.items())) + ".")
    off = {}
    for r in rows:
        o = r.get("objects") or {}
        if "refused" not in r and "buildings_off_2m" in o:
            n = off.setdefault(r["depth_kind"], [0, 0, 0.0])
            n[0] += o["buildings_off_2m"]
            n[1] += o["buildings"]
            n[2] = max(n[2], o["position_error_m_max"] if o["buildings"] else 0.0)
    if off:
        lines.append("Buildings placed over 2 m off (the footprint's center; a median hides them): "
                     + ", ".join(f"{k} {v[0]} of {v[1]} (worst {v[2]:.1f} m)" for k, v in sorted(off.items(), key=lambda kv: SWEEP_DEPTH_KINDS.index(kv[0])))
                     + ".")
    streaks = {}
    for r in rows:
        if "streak_ratio" in r and np.isfinite(r["streak_ratio"]):
            streaks.setdefault(r["depth_kind"].replace("_", " ") if r["depth_kind"].startswith("noisy") else "clean", []).append(r["streak_ratio"])
    if streaks:
        lines.append("Streaks (the hidden ground's roughness across the view over along it, against the truth's): "
                     + ", ".join(f"{k} depth median {np.median(v):.2f}, max {np.max(v):.2f} ({len(v)} cases)"
                                 for k, v in sorted(streaks.items())) + ".")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    from sketch2scene.synth.rugged import rugged_sweep_cases

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--worlds", type=int, default=12, help="how many of the 12 worlds (first N)")
    ap.add_argument("--workers", type=int, default=2, help="processes")
    ap.add_argument("--no-poisson", action="store_true", help="skip the Open3D Poisson baseline")
    ap.add_argument("--poisson-kinds", nargs="+", default=["metric"],
                    choices=list(SWEEP_DEPTH_KINDS), help="depth kinds that get the Poisson baseline")
    ap.add_argument("--poisson-elevations", nargs="+", type=float, default=[30.0],
                    help="elevations (deg) that get the Poisson baseline")
    ap.add_argument("--out", type=Path, default=ROOT / "bench" / "results", help="results folder")
    ap.add_argument("--doc", type=Path, default=ROOT / "docs" / "benchmarks-rugged.md", help="markdown table to write")
    ap.add_argument("--scenes", type=Path, default=None,
                    help="folder of rendered scenes: a case's scene there is reused, else rendered into it and kept")
    ap.add_argument("--from-json", type=Path, default=None,
                    help="write the table from this results file (an interrupted sweep's rugged-partial.json) and stop")
    args = ap.parse_args(argv)
    if args.from_json is not None:
        rows = json.loads(args.from_json.read_text())
        verdicts(rows)
        total = len(rugged_sweep_cases()) // 12 * args.worlds
        when = datetime.date.today().isoformat()
        if len(rows) < total:
            when += f", interrupted: {len(rows)} of {total} cases"
        args.doc.write_text(markdown(rows, when))
        print(markdown(rows, when))
        return 0
    poisson = not args.no_poisson
    # Not imported here: its threads must not be forked into the workers.
    if poisson and importlib.util.find_spec("open3d") is None:
        print("open3d is not installed (make bench installs it): Poisson skipped", file=sys.stderr)
        poisson = False
    cases = rugged_sweep_cases()
    seeds = sorted({c["seed"] for c in cases})[: args.worlds]
    cases = [c for c in cases if c["seed"] in seeds]
    spawn = multiprocessing.get_context("spawn")  # fresh workers: no forked OpenMP or numba threads
    with tempfile.TemporaryDirectory() as tmp, ProcessPoolExecutor(args.workers, mp_context=spawn) as pool:
        if args.scenes is not None:
            args.scenes.mkdir(parents=True, exist_ok=True)
        scenes = str(args.scenes) if args.scenes is not None else None
        def wants_poisson(c: dict) -> bool:
            return poisson and c["depth_kind"] in args.poisson_kinds and c["elevation_deg"] in args.poisson_elevations

        # Poisson cases first: they are the long ones, so the pool ends evenly.
        order = sorted(range(len(cases)), key=lambda k: not wants_poisson(cases[k]))
        futures = {pool.submit(run_case, cases[k], tmp, wants_poisson(cases[k]), scenes): k for k in order}
        done: dict[int, dict] = {}
        args.out.mkdir(parents=True, exist_ok=True)
        for f in as_completed(futures):
            r = done[futures[f]] = f.result()
            print(r["case"], "refused" if "refused" in r else f"rmse {r['rmse_rel']:.4f} griddata {r['baselines']['griddata']['rmse_rel']:.4f}",
                  flush=True)
            # Written as cases finish, so an interrupted sweep keeps what it measured.
            (args.out / "rugged-partial.json").write_text(json.dumps([done[k] for k in sorted(done)], indent=1, default=float))
        rows = [done[k] for k in sorted(done)]
    verdicts(rows)
    when = datetime.date.today().isoformat()
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / f"rugged-{when}.json").write_text(json.dumps(rows, indent=1, default=float))
    args.doc.write_text(markdown(rows, when))
    print(markdown(rows, when))
    return 0


if __name__ == "__main__":
    sys.exit(main())
