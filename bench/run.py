"""`make bench`: compile speed, memory and accuracy on synthetic scenes of several
sizes, measured in this run on this machine. Writes bench/results/<date>.json and
docs/benchmarks.md. Never part of `make test`; `--smoke` is a seconds-long run.

Each compile runs in a fresh process so its peak RSS is its own; the time reported
is the median over repeats of the in-process stage timings (imports excluded).
"""
from __future__ import annotations

import argparse
import datetime as dt
import json
import platform
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

ONE = r"""
import json, resource, sys, time
from pathlib import Path
from sketch2scene.pipeline import compile_folder
from sketch2scene.bundle.writer import serialize
from sketch2scene.synth.evaluate import evaluate_terrain, load_truth
scene = Path(sys.argv[1])
t0 = time.perf_counter()
r = compile_folder(scene)
files = serialize(r.bundle)
wall = time.perf_counter() - t0
m = evaluate_terrain(r.bundle, load_truth(scene), r.terrain.visible)
print(json.dumps({"stages_s": r.timings_s, "compile_s": sum(r.timings_s.values()), "wall_s": wall,
                  "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
                  "bundle_bytes": sum(len(b) for b in files.values()), "accuracy": m,
                  "heightmap_resolution": r.bundle.terrain.heightmap_resolution}))
"""


def run(sizes: list[int], repeats: int, out_dir: Path) -> dict:
    from sketch2scene.synth.render import synthesize
    from sketch2scene.synth.world import SynthOptions

    rows = []
    for size in sizes:
        scene = out_dir / f"scene-{size}"
        if not (scene / "scene.json").exists():
            synthesize(scene, SynthOptions(size_px=size, seed=0))
        runs = []
        for _ in range(repeats if size < 4096 else 1):
            proc = subprocess.run([sys.executable, "-c", ONE, str(scene)], capture_output=True, text=True, check=True)
            runs.append(json.loads(proc.stdout.strip().splitlines()[-1]))
        med = sorted(runs, key=lambda r: r["compile_s"])[len(runs) // 2]
        from PIL import Image

        w, h = Image.open(scene / "basemap.png").size
        med.update(size_px=size, pixels=w * h, runs=len(runs))
        rows.append(med)
        print(f"{size:5d} px  compile {med['compile_s']:7.2f} s  peak {med['peak_rss_mb']:7.0f} MB  "
              f"rmse {med['accuracy']['rmse_rel']:.4f}  water IoU {med['accuracy']['water_iou']:.3f}  "
              f"splat {med['accuracy']['splat_accuracy']:.3f}", flush=True)
    for r in rows:
        r["terrain_s"] = sum(v for k, v in r["stages_s"].items() if k in TERRAIN_STAGES)
    px = np.array([r["pixels"] for r in rows], float)

    def exponent(key: str) -> float | None:
        if len(rows) < 2:
            return None
        return float(np.polyfit(np.log(px), np.log(np.array([r[key] for r in rows], float)), 1)[0])

    return {"date": dt.date.today().isoformat(), "machine": f"{platform.machine()} {platform.processor()} cores={__import__('os').cpu_count()}",
            "python": platform.python_version(), "rows": rows, "time_exponent": exponent("compile_s"),
            "terrain_time_exponent": exponent("terrain_s")}


# Stages of the terrain part of the compile (load and objects excluded).
TERRAIN_STAGES = ("textures", "calibrate", "unproject", "rasterize", "fill", "water", "roads", "splat", "encode")


def markdown(result: dict) -> str:
    lines = [
        "# Benchmarks", "",
        f"Measured {result['date']} on {result['machine']}, Python {result['python']}, by `make bench`",
        "(`bench/run.py`). Synthetic scenes from `sketch2scene synth --seed 0` (200 m terrain, 30 m relief).",
        "Compile = median in-process stage time over repeats (4096: one run); peak = the compile process's max RSS.", "",
        "| image px | pixels | heightmap | compile s | terrain s | ratio to 1024 | peak MB | bundle MB | RMSE/range | visible RMSE/range | water IoU | splat acc. |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    base = next((r["compile_s"] for r in result["rows"] if r["size_px"] == 1024), None)
    for r in result["rows"]:
        a = r["accuracy"]
        ratio = f"{r['compile_s'] / base:.2f}" if base else "-"
        lines.append(f"| {r['size_px']} | {r['pixels']:,} | {r['heightmap_resolution']}^2 | {r['compile_s']:.2f} | {r['terrain_s']:.2f} | {ratio} | "
                     f"{r['peak_rss_mb']:.0f} | {r['bundle_bytes'] / 1e6:.1f} | {a['rmse_rel']:.4f} | {a['rmse_visible_rel']:.4f} | "
                     f"{a['water_iou']:.3f} | {a['splat_accuracy']:.3f} |")
    if result["time_exponent"] is not None:
        lines += ["", f"Whole compile time grows as pixels^{result['time_exponent']:.2f}, the terrain stages as "
                  f"pixels^{result['terrain_time_exponent']:.2f} (least-squares fits over the sizes above; 1.0 = linear). "
                  "The objects stage costs per instance (a box fit per building), not per pixel, so it dominates small "
                  "images and makes the whole compile look sublinear."]
    stage_names = list(result["rows"][-1]["stages_s"])
    lines += ["", "Per stage, seconds:", "", "| image px | " + " | ".join(stage_names) + " |", "|---|" + "---|" * len(stage_names)]
    for r in result["rows"]:
        lines.append(f"| {r['size_px']} | " + " | ".join(f"{r['stages_s'].get(n, 0):.2f}" for n in stage_names) + " |")
    return "\n".join(lines) + "\n"


def main() -> int:
    p = argparse.ArgumentParser()
    p.add_argument("--sizes", type=int, nargs="+", default=[512, 1024, 2048, 4096])
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--smoke", action="store_true", help="one small size, one run, no docs update")
    args = p.parse_args()
    work = ROOT / "build" / "bench"
    work.mkdir(parents=True, exist_ok=True)
    if args.smoke:
        run([256], 1, work)
        return 0
    result = run(args.sizes, args.repeats, work)
    out = ROOT / "bench" / "results" / f"{result['date']}.json"
    out.write_text(json.dumps(result, indent=2, sort_keys=True) + "\n")
    (ROOT / "docs" / "benchmarks.md").write_text(markdown(result))
    print(f"wrote {out} and docs/benchmarks.md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
