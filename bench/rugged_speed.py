"""Speed of the heightmap stages on rugged ground, for `make bench`:

    .venv/bin/python bench/rugged_speed.py [--sizes 512 1024 2048] [--elevations 20 25 30 45]
        [--no-poisson] [--doc FILE]

Two tables, each method in a fresh process (bench/baselines.py: libraries imported
before the clock starts; ours is the median of three warm calls of
reconstruct_heightfield, i.e. calibrate + unproject + rasterize + fill):

* by size: one rugged world (synth.rugged, seed 101, sea, 30 deg, metric depth)
  rendered at each image size onto a heightmap of size + 1 a side; ours against
  scipy griddata and the paper's Poisson route (Open3D, depth 9), as ratios measured
  in the same run;
* by hidden share: the same world at 2049^2 seen from lower and higher elevations,
  so that from a few percent to most of the terrain is hidden and filled; the fill
  stage's own seconds (from the compile's stage timings, median of three) per
  million grid cells, which stays flat when the cost is bounded by the grid and not
  by the share of holes.
"""
from __future__ import annotations

import argparse
import importlib.util
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BASELINES = ROOT / "bench" / "baselines.py"

FILL = r"""
import json, sys, statistics
from pathlib import Path
from sketch2scene.pipeline import compile_folder
from sketch2scene.defaults import TerrainOptions
from sketch2scene.scene.loader import load_scene
from sketch2scene.terrain.compile import _Timer, reconstruct_heightfield
scene = load_scene(Path(sys.argv[1]))
reconstruct_heightfield(scene, TerrainOptions())  # numba's kernel cache, lazily imported libraries
runs = []
for _ in range(3):
    t = _Timer()
    relief = reconstruct_heightfield(scene, TerrainOptions(), t)
    runs.append(dict(t.timings))
hidden = float(1.0 - relief.visible.mean())
print(json.dumps({"hidden": hidden, "cells": int(relief.visible.size),
                  "stages_s": {k: statistics.median(r[k] for r in runs) for k in runs[0]}}))
"""


def render(folder: Path, size_px: int, elevation_deg: float) -> Path:
    """A rugged scene folder (seed 101, sea) at size_px, heightmap size_px + 1."""
    from sketch2scene.synth.render import synthesize
    from sketch2scene.synth.rugged import RuggedOptions

    out = folder / f"rugged-{size_px}-{elevation_deg:g}"
    if not (out / "scene.json").is_file():
        synthesize(out, RuggedOptions(seed=101, water="sea", relief_m=90.0, size_px=size_px, grid_resolution=size_px + 1,
                                      elevation_deg=elevation_deg))
    return out


def method(scene: Path, bundle: Path, name: str) -> dict:
    out = subprocess.run([sys.executable, str(BASELINES), str(scene), str(bundle), name], capture_output=True, text=True,
                         env=os.environ, check=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def compiled(scene: Path, folder: Path) -> Path:
    from sketch2scene.bundle.writer import write_bundle
    from sketch2scene.pipeline import compile_folder

    out = folder / (scene.name + "-bundle")
    if not (out / "manifest.json").is_file():
        write_bundle(compile_folder(scene).bundle, out)
    return out


def fill_run(scene: Path) -> dict:
    out = subprocess.run([sys.executable, "-c", FILL, str(scene)], capture_output=True, text=True, env=os.environ,
                         check=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="+", default=[512, 1024, 2048])
    ap.add_argument("--elevations", type=float, nargs="+", default=[20.0, 25.0, 30.0, 45.0])
    ap.add_argument("--hidden-size", type=int, default=2048, help="image px of the hidden-share table")
    ap.add_argument("--no-poisson", action="store_true")
    ap.add_argument("--scenes", type=Path, default=None, help="keep the rendered scenes here (default: temporary)")
    ap.add_argument("--doc", type=Path, default=None, help="write the tables here too")
    args = ap.parse_args()
    poisson = not args.no_poisson and importlib.util.find_spec("open3d") is not None
    if not args.no_poisson and not poisson:
        print("open3d is not installed (make bench installs it): Poisson skipped", file=sys.stderr)
    lines = [f"Load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores at the start.", "",
             "| image px | heightmap | ours s | griddata s | poisson9 s | griddata / ours | poisson9 / ours | "
             "ours RMSE | griddata RMSE | poisson9 RMSE |", "|---|---|---|---|---|---|---|---|---|---|"]
    with tempfile.TemporaryDirectory() as tmp:
        folder = args.scenes or Path(tmp)
        folder.mkdir(parents=True, exist_ok=True)
        for px in args.sizes:
            scene = render(folder, px, 30.0)
            bundle = compiled(scene, folder)
            got = {m: method(scene, bundle, m) for m in ["ours", "griddata"] + (["poisson9"] if poisson else [])}
            o = got["ours"]["seconds"]
            p = got.get("poisson9")
            g = got["griddata"]
            p_s, p_ratio, p_rmse = ((f"{p['seconds']:.2f}", f"{p['seconds'] / o:.1f}x", f"{p['rmse_rel']:.4f}") if p
                                    else ("-", "-", "-"))
            lines.append(f"| {px} | {px + 1}^2 | {o:.2f} | {g['seconds']:.2f} | {p_s} | {g['seconds'] / o:.1f}x | "
                         f"{p_ratio} | {got['ours']['rmse_rel']:.4f} | {g['rmse_rel']:.4f} | {p_rmse} |")
            print(lines[-1], flush=True)
        lines += ["", f"Hidden share at {args.hidden_size + 1}^2 (fill = the fill stage's seconds, line-of-sight bound "
                  "and below-ray prior included):", "",
                  "| elevation deg | hidden | fill s | fill s per M cells | heightmap stages s |", "|---|---|---|---|---|"]
        for el in args.elevations:
            scene = render(folder, args.hidden_size, el)
            r = fill_run(scene)
            st = r["stages_s"]
            total = sum(st.get(k, 0.0) for k in ("calibrate", "unproject", "rasterize", "fill"))
            lines.append(f"| {el:g} | {r['hidden']:.2f} | {st['fill']:.2f} | {st['fill'] / (r['cells'] / 1e6):.3f} | "
                         f"{total:.2f} |")
            print(lines[-1], flush=True)
    text = "\n".join(lines) + "\n"
    if args.doc:
        args.doc.write_text(text)
    else:
        print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
