"""`make bench`: compile speed, memory and accuracy on synthetic scenes of several
sizes, measured in this run on this machine. Writes build/bench/<date>.json and
build/bench/benchmarks.md (--out for another folder; --publish also writes
bench/results/<date>.json and docs/benchmarks.md). Never part of `make test`;
`--smoke` is a seconds-long run that prints its tables with their headers.

Each compile runs in a fresh process so its peak RSS is its own; the time reported
is the median over repeats of the in-process stage timings (imports excluded).
"""
from __future__ import annotations

import argparse
import datetime as dt
import json
import platform
import time
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

ONE = r"""
import json, resource, sys, time
from pathlib import Path
from sketch2scene.pipeline import compile_folder
from sketch2scene.bundle.writer import serialize, write_files
from sketch2scene.synth.evaluate import evaluate_objects, evaluate_terrain, load_truth
scene = Path(sys.argv[1])
# The first compile in a process also starts numba's threading layer, loads its
# kernel cache and imports lazily loaded libraries: timed, then a warm compile.
t0 = time.perf_counter()
cold = compile_folder(scene)
cold_s = time.perf_counter() - t0
peak_cold = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
del cold
t0 = time.perf_counter()
r = compile_folder(scene)
files = serialize(r.bundle)
wall = time.perf_counter() - t0
if len(sys.argv) > 2:
    write_files(files, Path(sys.argv[2]))
truth = load_truth(scene)
m = evaluate_terrain(r.bundle, truth, r.terrain.visible)
print(json.dumps({"stages_s": r.timings_s, "compile_s": sum(r.timings_s.values()), "wall_s": wall, "cold_compile_s": cold_s,
                  "peak_rss_mb": peak_cold, "bundle_bytes": sum(len(b) for b in files.values()), "accuracy": m,
                  "objects_accuracy": evaluate_objects(r.bundle, truth),
                  "heightmap_resolution": r.bundle.terrain.heightmap_resolution}))
"""

USD = r"""
import json, resource, sys, time
from pathlib import Path
from sketch2scene.bundle.reader import read_bundle
from sketch2scene.export.usd_check import usd_validation_errors
from sketch2scene.export.usd import export_usd
t0 = time.perf_counter()
b = read_bundle(Path(sys.argv[1]))
t1 = time.perf_counter()
export_usd(b, Path(sys.argv[2]))
t2 = time.perf_counter()
errors = usd_validation_errors(Path(sys.argv[2]))
t3 = time.perf_counter()
print(json.dumps({"read_s": t1 - t0, "export_s": t2 - t1, "validate_s": t3 - t2, "errors": len(errors),
                  "usdc_mb": Path(sys.argv[2]).stat().st_size / 1e6,
                  "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
"""

def stage_bytes(pixels: int, r: int, a: int, layers: int) -> dict[str, tuple[int, int]]:
    """(bytes read, bytes written) that each stage must touch: rasterize reads the
    slice samples (t, y, source: 24 B per pixel) and writes height and source per
    vertex (16 B); fill reads heights and visibility (9 B per vertex) and writes
    heights (8 B); splat reads a class per vertex and writes L weights per texel."""
    return {"rasterize": (24 * pixels, 16 * r * r), "fill": (9 * r * r, 8 * r * r), "splat": (r * r, a * a * layers)}


def copy_floor_s(read_bytes: int, write_bytes: int, repeats: int = 5) -> float:
    """Median time for plain numpy to read read_bytes once and write write_bytes once
    into freshly allocated memory (as a stage writes its outputs): a copy of the
    common part, then the rest read (a sum) or written (a fill)."""
    src = np.ones(max(read_bytes, 8) // 8, dtype=np.float64)
    n_write = max(write_bytes, 8) // 8
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        dst = np.empty(n_write, dtype=np.float64)
        n = min(src.size, dst.size)
        np.copyto(dst[:n], src[:n])
        if dst.size > n:
            dst[n:].fill(1.0)
        if src.size > n:
            np.add.reduce(src[n:])
        times.append(time.perf_counter() - t0)
        del dst
    return float(np.median(times))


def run(sizes: list[int], repeats: int, out_dir: Path, baseline_max: int = 4096) -> dict:
    from sketch2scene.synth.render import synthesize
    from sketch2scene.synth.world import SynthOptions

    rows = []
    for size in sizes:
        scene = out_dir / f"scene-{size}"
        if not (scene / "scene.json").exists():
            synthesize(scene, SynthOptions(size_px=size, seed=0))
        runs = []
        bundle_dir = out_dir / f"bundle-{size}"
        for k in range(repeats):
            extra = [str(bundle_dir)] if k == 0 else []
            proc = subprocess.run([sys.executable, "-c", ONE, str(scene), *extra], capture_output=True, text=True, check=True)
            runs.append(json.loads(proc.stdout.strip().splitlines()[-1]))
        med = sorted(runs, key=lambda r: r["compile_s"])[len(runs) // 2]
        # Each stage's own median over the runs: the floor ratios compare one stage,
        # and the run with the median total need not have the median stage.
        med["stage_median_s"] = {k: float(np.median([run["stages_s"][k] for run in runs])) for k in med["stages_s"]}
        from PIL import Image

        w, h = Image.open(scene / "basemap.png").size
        med.update(size_px=size, pixels=w * h, runs=len(runs))
        usd = subprocess.run([sys.executable, "-c", USD, str(bundle_dir), str(out_dir / f"usd-{size}" / "scene.usdc")],
                             capture_output=True, text=True, check=True)
        med["usd"] = json.loads(usd.stdout.strip().splitlines()[-1])
        methods = ["ours", "nearest"] + (["griddata", "poisson9", "poisson10"] if size <= baseline_max else [])
        med["baselines"] = {m: method_run(scene, bundle_dir, m) for m in methods}
        nlayers = len(json.loads((bundle_dir / "manifest.json").read_text())["terrain"]["layers"])
        nbytes = stage_bytes(w * h, med["heightmap_resolution"], med["heightmap_resolution"] - 1, nlayers)
        med["floor_s"] = {k: copy_floor_s(*v) for k, v in nbytes.items()}
        med["floor_bytes"] = {k: v[0] + v[1] for k, v in nbytes.items()}
        med["floors_interleaved"] = floors_run(scene)
        rows.append(med)
        print(f"{size:5d} px  compile {med['compile_s']:7.2f} s  peak {med['peak_rss_mb']:7.0f} MB  "
              f"rmse {med['accuracy']['rmse_rel']:.4f}  water IoU {med['accuracy']['water_iou']:.3f}  "
              f"splat {med['accuracy']['splat_accuracy']:.3f}  footprint IoU {med['objects_accuracy']['footprint_iou_median']:.3f}  "
              f"tree recall {med['objects_accuracy']['tree_recall']:.3f}", flush=True)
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


def method_run(scene: Path, bundle_dir: Path, method: str) -> dict:
    """One heightmap method (bench/baselines.py) in a fresh process."""
    proc = subprocess.run([sys.executable, str(ROOT / "bench" / "baselines.py"), str(scene), str(bundle_dir), method],
                          capture_output=True, text=True)
    if proc.returncode == 0:
        return json.loads(proc.stdout.strip().splitlines()[-1])
    return {"error": proc.stderr.strip().splitlines()[-1][:200] if proc.stderr.strip() else "failed"}


def floors_run(scene: Path, rounds: int = 7) -> dict:
    """The floor-target stages alone, each back to back with its floor (bench/floors.py), in a fresh process."""
    proc = subprocess.run([sys.executable, str(ROOT / "bench" / "floors.py"), str(scene), str(rounds)],
                          capture_output=True, text=True, check=True)
    return json.loads(proc.stdout.strip().splitlines()[-1])


SWEEP_METHODS = ("ours", "griddata", "poisson9", "poisson10")


def seed_sweep(out_dir: Path, size: int, seeds: list[int]) -> list[dict]:
    """Our heightmap against the baselines on several random worlds of one size, so
    the accuracy comparison does not rest on one world."""
    from sketch2scene.synth.render import synthesize
    from sketch2scene.synth.world import SynthOptions

    rows = []
    for seed in seeds:
        scene, bundle_dir = out_dir / f"sweep-{size}-{seed}", out_dir / f"sweep-bundle-{size}-{seed}"
        if not (scene / "scene.json").exists():
            synthesize(scene, SynthOptions(size_px=size, seed=seed))
        subprocess.run([sys.executable, "-c", ONE, str(scene), str(bundle_dir)], capture_output=True, text=True, check=True)
        rows.append({"seed": seed, **{m: method_run(scene, bundle_dir, m) for m in SWEEP_METHODS}})
        print(f"sweep {size} px seed {seed}: " + ", ".join(f"{m} {rows[-1][m].get('rmse_rel', float('nan')):.4f}"
                                                        for m in SWEEP_METHODS), flush=True)
    return rows


# Stages of the terrain part of the compile (load and objects excluded).
TERRAIN_STAGES = ("textures", "calibrate", "unproject", "rasterize", "fill", "labels", "water", "roads", "splat", "layers",
                  "encode")


def _interleaved_rows(result: dict, cells) -> list[str]:
    """One table row per size from bench/floors.py's measurements: cells(stage's
    figures) for rasterize, fill and splat."""
    return [f"| {r['size_px']} | " + " | ".join(cells(r["floors_interleaved"][k]) for k in ("rasterize", "fill", "splat")) + " |"
            for r in result["rows"]]


def markdown(result: dict, rugged_docs: Path = ROOT / "docs") -> str:
    lines = [
        "# Benchmarks", "",
        f"Measured {result['date']} on {result['machine']}, Python {result['python']}, by `make bench`",
        "(`bench/run.py`). Synthetic scenes from `sketch2scene synth --seed 0` (200 m terrain, 30 m relief).",
        "Each run is a fresh process that compiles twice: cold = the first compile (numba's threading layer and kernel cache, "
        "lazily imported libraries), compile = the sum of the stage times of the second (warm); the median run of the repeats is shown. "
        "Peak = the process's max RSS after the first compile.", "",
        "| image px | pixels | heightmap | cold s | compile s | terrain s | ratio to 1024 | peak MB | bundle MB | RMSE/range | visible RMSE/range | water IoU | splat acc. |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    base = next((r["compile_s"] for r in result["rows"] if r["size_px"] == 1024), None)
    for r in result["rows"]:
        a = r["accuracy"]
        ratio = f"{r['compile_s'] / base:.2f}" if base else "-"
        lines.append(f"| {r['size_px']} | {r['pixels']:,} | {r['heightmap_resolution']}^2 | {r.get('cold_compile_s', 0):.2f} | "
                     f"{r['compile_s']:.2f} | {r['terrain_s']:.2f} | {ratio} | "
                     f"{r['peak_rss_mb']:.0f} | {r['bundle_bytes'] / 1e6:.1f} | {a['rmse_rel']:.4f} | {a['rmse_visible_rel']:.4f} | "
                     f"{a['water_iou']:.3f} | {a['splat_accuracy']:.3f} |")
    if result["time_exponent"] is not None:
        lines += ["", f"Whole compile time grows as pixels^{result['time_exponent']:.2f}, the terrain stages as "
                  f"pixels^{result['terrain_time_exponent']:.2f} (least-squares fits over the sizes above; 1.0 = linear). "
                  "The objects stage costs per instance (a box fit per building), not per pixel, so it dominates small "
                  "images and makes the whole compile look sublinear."]
    lines += ["", "## Objects against ground truth (the same compiles)", "",
              "Buildings matched to the true ones by the prefab's source instance (those with at least 50 visible pixels): "
              "medians of footprint IoU, footprint-center position error, height error relative to the true height, and yaw "
              "error (modulo the box's quarter turns); tree recall = visible trees (20 px or more) with a placed tree within "
              "2 m (`synth/evaluate.py:evaluate_objects`).", "",
              "| image px | buildings | missing | duplicated | footprint IoU | position error m | height error | yaw error deg | tree recall | visible trees |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    for r in result["rows"]:
        o = r["objects_accuracy"]
        lines.append(f"| {r['size_px']} | {o['buildings']} | {o['buildings_missing']} | {o['buildings_duplicated']} | "
                     f"{o['footprint_iou_median']:.3f} | {o['position_error_m_median']:.2f} | {o['height_error_rel_median']:.3f} | "
                     f"{o['yaw_error_deg_median']:.1f} | {o['tree_recall']:.3f} | {o['trees_visible']} |")
    lines += ["", "## Heightmap: ours and the baselines (same inputs, same grid, this run)", "",
              "Each method in its own process, timed from the scene's points to a height per grid vertex, libraries imported "
              "before the clock starts. Ours = `reconstruct_heightfield` (calibrate + unproject + rasterize + fill): "
              "warm = median of three calls after a first, cold one (which loads numba's kernel cache). "
              "RMSE over land vertices the method covers, against the true heights, relative to the height range; coverage = "
              "share of land vertices with a height. Ratio = our warm time / the method's time (below 1 = we are faster).", "",
              "| image px | method | seconds | ratio ours/method | RMSE/range | coverage | peak MB |", "|---|---|---|---|---|---|---|"]
    for r in result["rows"]:
        methods = r.get("baselines", {})
        mine = methods.get("ours", {})
        for name, b in methods.items():
            if "error" in b:
                lines.append(f"| {r['size_px']} | {name} | failed: {b['error']} | | | | |")
                continue
            if name == "ours":
                lines.append(f"| {r['size_px']} | **ours** (cold {b['cold_seconds']:.2f} s) | {b['seconds']:.2f} | 1.00 | "
                             f"{b['rmse_rel']:.4f} | {b['coverage']:.3f} | {b['peak_rss_mb']:.0f} |")
                continue
            ratio = f"{mine['seconds'] / max(b['seconds'], 1e-9):.3f}" if "seconds" in mine else "-"
            lines.append(f"| {r['size_px']} | {name} | {b['seconds']:.2f} | {ratio} | "
                         f"{b['rmse_rel']:.4f} | {b['coverage']:.3f} | {b['peak_rss_mb']:.0f} |")
    if result.get("sweep"):
        sw = result["sweep"]
        lines += ["", f"### Across worlds ({sw['size_px']} px, `synth --seed` 0-{len(sw['rows']) - 1})", "",
                  "The same comparison on several random worlds (RMSE/range; seconds in brackets).", "",
                  "| seed | " + " | ".join(SWEEP_METHODS) + " | ours faster than poisson9 by | ours RMSE <= best Poisson |",
                  "|---|" + "---|" * (len(SWEEP_METHODS) + 2)]
        for row in sw["rows"]:
            cells = [f"{row[m]['rmse_rel']:.4f} ({row[m]['seconds']:.2f} s)" if "rmse_rel" in row[m] else "failed" for m in SWEEP_METHODS]
            ours, p9, p10 = row["ours"], row["poisson9"], row["poisson10"]
            if all("rmse_rel" in x for x in (ours, p9, p10)):
                speed = f"{p9['seconds'] / max(ours['seconds'], 1e-9):.0f}x"
                better = "yes" if ours["rmse_rel"] <= min(p9["rmse_rel"], p10["rmse_rel"]) else "no"
            else:
                speed, better = "-", "-"
            lines.append(f"| {row['seed']} | " + " | ".join(cells) + f" | {speed} | {better} |")
    lines += ["", "## Distance from the memory-bandwidth floor", "",
              "Floor = plain numpy reading the bytes the stage must read once and writing the bytes it must write once into "
              "fresh memory (a copy of the common part, then a sum or a fill of the rest), timed in this run; bytes per stage "
              "in `bench/run.py:stage_bytes`. Ratio = warm stage time (its median over the runs) / floor. The splat stage is "
              "the weights (class per vertex to weights per texel); choosing the layers' texture tiles is the `layers` stage. "
              "GB/s = the bytes the floor streams per second: where it is far above the large sizes' rate, the bytes sat in "
              "the caches and the floor is a cache copy, not the memory-bandwidth limit.", "",
              "| image px | rasterize s | floor s | ratio | fill s | floor s | ratio | splat s | floor s | ratio | floor GB/s (rasterize, splat) |",
              "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in result["rows"]:
        cells = []
        for k in ("rasterize", "fill", "splat"):
            t, f = r["stage_median_s"].get(k, 0.0), r["floor_s"][k]
            cells += [f"{t:.3f}", f"{f:.4f}", f"{t / max(f, 1e-9):.1f}x"]
        cells.append(", ".join(f"{r['floor_bytes'][k] / max(r['floor_s'][k], 1e-9) / 1e9:.0f}" for k in ("rasterize", "splat")))
        lines.append(f"| {r['size_px']} | " + " | ".join(cells) + " |")
    rounds = result["rows"][0]["floors_interleaved"]["splat"]["rounds"]
    lines += ["", "The same stages alone (`bench/floors.py`: the compile's inputs; per round each stage three times, "
              f"then its floor three times, medians kept; {rounds} rounds in one process), so that both see the same "
              "machine: a stage and a floor timed minutes apart on this shared VM drift by up to 1.5x, and memory the VM "
              "has not touched yet costs a host fault per page the first time. Ratio = the median of the per-round ratios.", "",
              "| image px | rasterize s | floor s | ratio | fill s | floor s | ratio | splat s | floor s | ratio |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    lines += _interleaved_rows(result, lambda f: f"{f['stage_s']:.3f} | {f['floor_s']:.4f} | {f['ratio']:.1f}x")
    rates = [r["floors_interleaved"]["memory_gbps"] for r in result["rows"]]
    lines += ["", "Against the memory's own rate: where a stage's arrays fit in the caches, a copy of them is a cache copy "
              "(the GB/s above), not the memory-bandwidth limit. The same rounds also stream 1 GiB through memory "
              f"(`bench/floors.py:STREAM_BYTES`, far beyond the caches: {min(rates):.1f}-{max(rates):.1f} GB/s in this run); "
              "memory floor = the stage's bytes at that rate, ratio = stage / memory floor (median of the per-round ratios).", "",
              "| image px | rasterize memory floor s | ratio | fill memory floor s | ratio | splat memory floor s | ratio |",
              "|---|---|---|---|---|---|---|"]
    lines += _interleaved_rows(result, lambda f: f"{f['memory_floor_s']:.4f} | {f['memory_ratio']:.1f}x")
    lines += ["", "Where the splat is far from its floor it is arithmetic, not bytes: per field cell of its blend (k x k "
              "vertices, k = 1 at 512 px, so one cell per texel) it blurs every layer. Its blur alone (OpenCV's Gaussian "
              "of the layer fields, `terrain/splat.py:blend_fields`, timed in the same rounds) against the splat's memory "
              "floor, and so its last step alone (blended fields to quantized texels, `terrain/kernels.py:texel_splat`):", "",
              "| image px | splat s | blend alone s | texels alone s | splat / memory floor | blend / splat's memory floor | texels / splat's memory floor |",
              "|---|---|---|---|---|---|---|"]
    for r in result["rows"]:
        f, b, x = (r["floors_interleaved"][k] for k in ("splat", "splat_blend", "splat_texels"))
        lines.append(f"| {r['size_px']} | {f['stage_s']:.4f} | {b['stage_s']:.4f} | {x['stage_s']:.4f} | {f['memory_ratio']:.1f}x | "
                     f"{b['memory_ratio']:.1f}x | {x['memory_ratio']:.1f}x |")
    lines += ["", "## USD export of the same bundles", "",
              "| image px | read + validate bundle s | export s | pxr.UsdValidation s | errors | .usdc MB | peak MB |", "|---|---|---|---|---|---|---|"]
    for r in result["rows"]:
        u = r["usd"]
        lines.append(f"| {r['size_px']} | {u['read_s']:.2f} | {u['export_s']:.2f} | {u['validate_s']:.2f} | {u['errors']} | {u['usdc_mb']:.0f} | {u['peak_rss_mb']:.0f} |")
    stage_names = list(result["rows"][-1]["stages_s"])
    lines += ["", "## Per stage, seconds", "", "| image px | " + " | ".join(stage_names) + " |", "|---|" + "---|" * len(stage_names)]
    for r in result["rows"]:
        lines.append(f"| {r['size_px']} | " + " | ".join(f"{r['stages_s'].get(n, 0):.2f}" for n in stage_names) + " |")
    lines += rugged_section(rugged_docs)
    return "\n".join(lines) + "\n"


def rugged_section(docs: Path) -> list[str]:
    """The rugged-ground section: the summary lines of the sweep and speed tables that
    bench/rugged_sweep.py and bench/rugged_speed.py wrote into `docs` (they run on
    their own in `make bench`: the sweep takes far longer than this file's runs)."""
    lines = ["", "## Rugged ground and monocular depth", "",
             "Whole per-case tables: [benchmarks-rugged.md](benchmarks-rugged.md) (`bench/rugged_sweep.py`: rugged worlds x "
             "elevations 25-45 deg x depth metric, affine, disparity, noisy affine, against griddata and the paper's Poisson "
             "route) and [benchmarks-rugged-speed.md](benchmarks-rugged-speed.md) (`bench/rugged_speed.py`: the heightmap "
             "stages against Poisson and griddata at 513^2-2049^2)."]
    sweep = docs / "benchmarks-rugged.md"
    if sweep.exists():
        text = sweep.read_text().splitlines()
        title = next((t for t in text if t.startswith("# ")), "")
        keep = [t for t in text if t.startswith(("Cases meeting", "Failed targets", "Poisson "))]
        lines += ["", f"From {title[2:] or 'the sweep'}:", ""] + [f"- {t}" for t in keep]
    return lines


def _with_header(text: str, match) -> list[str]:
    """The first table row of `text` for which match(line) holds, after its table's
    header and separator lines."""
    lines = text.splitlines()
    k = next(i for i, line in enumerate(lines) if match(line))
    start = k
    while start > 0 and lines[start - 1].startswith("|"):
        start -= 1
    return lines[start:min(start + 2, k)] + [lines[k]]


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--sizes", type=int, nargs="+", default=[512, 1024, 2048, 4096], help="concept image widths, pixels")
    p.add_argument("--repeats", type=int, default=3, help="compiles per size (the median is reported)")
    p.add_argument("--smoke", action="store_true", help="one small size, one run, tables printed, nothing written but scratch")
    p.add_argument("--out", type=Path, default=ROOT / "build" / "bench",
                   help="folder for the scratch scenes and bundles, the results JSON and benchmarks.md (default build/bench)")
    p.add_argument("--publish", action="store_true",
                   help="also write the results into the source tree: bench/results/<date>.json and docs/benchmarks.md")
    args = p.parse_args()
    work = args.out.absolute()
    work.mkdir(parents=True, exist_ok=True)
    if args.smoke:
        result = run([256], 1, work, baseline_max=0)
        table = markdown(result)  # rendered, not written: the docs keep the full run's table
        sections = [("", table, lambda line: "**ours**" in line)]
        for label, marker in (("interleaved", "The same stages alone"), ("memory rate", "Against the memory's own rate"),
                              ("objects", "## Objects against ground truth"), ("splat blend", "Its blur alone")):
            sections.append((label + " ", table.split(marker, 1)[1], lambda line: line.startswith("| 256 |")))
        for prefix, text, match in sections:
            print()
            for line in _with_header(text, match):
                print(prefix + line)
        return 0
    result = run(args.sizes, args.repeats, work)
    result["sweep"] = {"size_px": 512, "rows": seed_sweep(work, 512, [0, 1, 2, 3, 4, 5])}
    text = json.dumps(result, indent=2, sort_keys=True) + "\n"
    # The rugged tables this `make bench` wrote beside it (they run first), else the published ones.
    rugged_docs = work if (work / "benchmarks-rugged.md").exists() and not args.publish else ROOT / "docs"
    outputs = [(work / f"{result['date']}.json", text), (work / "benchmarks.md", markdown(result, rugged_docs))]
    if args.publish:
        outputs += [(ROOT / "bench" / "results" / f"{result['date']}.json", text), (ROOT / "docs" / "benchmarks.md", outputs[1][1])]
    for path, body in outputs:
        path.write_text(body)
    print("wrote " + ", ".join(str(path) for path, _ in outputs))
    return 0


if __name__ == "__main__":
    sys.exit(main())
