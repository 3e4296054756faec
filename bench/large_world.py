"""Large worlds on Dask: an N x N world of R^2 tiles from one large sketch.

    .venv/bin/python bench/large_world.py --out build/bench [--grid 8x8] [--tile-resolution 1025]
        [--size-m 1600] [--workers 1 2] [--doc docs/benchmarks-large-worlds.md]

Measures, in one run and each build in its own process (the command line, as a user
runs it):
- the baseline: ONE tile's compile, the ordinary one-terrain `sketch` command on the
  part of the sketch one tile covers (its size, R, cell), wall time and peak memory;
- the world, once per worker count: wall time, peak memory (the summed RSS of the
  build's whole process tree: client and scheduler, nannies, workers, sampled every
  0.1 s), seconds per tile, and whether the worlds are byte-identical;
- the scheduler's overhead per task (no-op tasks on a LocalCluster);
and projects a 64 x 64 world on 16 machines from the measured per-tile cost, the
overhead and the serial parts (plan, publish). Writes <out>/large-world.json and the
markdown (--doc, default <out>/benchmarks-large-worlds.md).
"""
from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import platform
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import psutil
from PIL import Image

ROOT = Path(__file__).resolve().parents[1]
CLI = "import sys; from sketch2scene.cli import main; sys.exit(main(sys.argv[1:]))"


def measured(argv: list[str], log: Path) -> dict:
    """Run the CLI; wall seconds and the peak of its process tree's summed RSS (MB)."""
    env = {**os.environ, "PYTHONPATH": str(ROOT / "compiler") + os.pathsep + os.environ.get("PYTHONPATH", "")}
    t0 = time.perf_counter()
    with open(log, "w") as fh:
        proc = subprocess.Popen([sys.executable, "-c", CLI, *argv], stdout=fh, stderr=subprocess.STDOUT, env=env)
        top = psutil.Process(proc.pid)
        peak, peak_procs, each = 0, 0, []
        while proc.poll() is None:
            try:
                procs = [top] + top.children(recursive=True)
                sizes = []
                for p in procs:
                    try:
                        sizes.append(p.memory_info().rss)
                    except psutil.Error:
                        pass
                if sum(sizes) > peak:
                    peak, peak_procs, each = sum(sizes), len(sizes), sizes
            except psutil.Error:
                pass
            time.sleep(0.1)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(argv)} failed ({proc.returncode}); see {log}:\n{log.read_text()[-3000:]}")
    return {"wall_s": round(wall, 2), "peak_rss_mb": round(peak / 2**20, 1), "processes_at_peak": peak_procs,
            "rss_mb_at_peak": [round(v / 2**20) for v in each]}  # the build's process first, then its children


def tree_digest(root: Path) -> str:
    h = hashlib.sha256()
    for p in sorted(root.rglob("*")):
        if p.is_file():
            h.update(p.relative_to(root).as_posix().encode() + b"\0" + hashlib.sha256(p.read_bytes()).digest())
    return h.hexdigest()


def scheduler_overhead(n_tasks: int = 400) -> dict:
    """Seconds per no-op task submitted and gathered on a 2-worker LocalCluster (the
    scheduler's and the transport's cost, without work)."""
    sys.path.insert(0, str(ROOT / "compiler"))
    from sketch2scene.tiles.schedule import _identity, connect

    import distributed

    c = connect(2)
    try:
        warm = [c.client.submit(_identity, k, pure=False) for k in range(20)]
        c.client.gather(warm)
        t0 = time.perf_counter()
        futs = [c.client.submit(_identity, k, pure=False) for k in range(n_tasks)]
        for _ in distributed.as_completed(futs):
            pass
        per = (time.perf_counter() - t0) / n_tasks
    finally:
        c.close()
    return {"tasks": n_tasks, "per_task_s": round(per, 5)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="build/bench", help="scratch and results folder")
    ap.add_argument("--grid", default="8x8", help="tiles NxN (default 8x8)")
    ap.add_argument("--tile-resolution", type=int, default=1025, help="heights per tile side (default 1025)")
    ap.add_argument("--size-m", type=float, default=1600.0, help="world side, meters (default 1600: 0.2 m cells at 8x8 of 1025)")
    ap.add_argument("--sketch-px", type=int, default=2048, help="side of the drawn sketch (default 2048)")
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2], help="worker counts to build with (default 1 2)")
    ap.add_argument("--doc", help="markdown to write (default <out>/benchmarks-large-worlds.md)")
    ap.add_argument("--keep", action="store_true", help="keep the worlds (they are removed after measuring)")
    args = ap.parse_args(argv)
    sys.path.insert(0, str(ROOT / "compiler"))
    from sketch2scene.synth.sketches import draw_sketch

    out = Path(args.out) / "large-world"
    out.mkdir(parents=True, exist_ok=True)
    n = int(args.grid.lower().split("x")[0])
    r = args.tile_resolution
    tile_m = args.size_m / n
    cell_m = args.size_m / (n * (r - 1))
    big = out / "large-sketch.png"
    Image.fromarray(draw_sketch("river_village", args.sketch_px, 0, True)).save(big)
    # One tile's share of the sketch (the middle tile's), padded to the same aspect.
    px = args.sketch_px // n
    mid = (n // 2) * px
    one = out / "one-tile-sketch.png"
    Image.open(big).crop((mid, mid, mid + px, mid + px)).save(one)
    print(f"large world bench: {n}x{n} tiles of {r}^2 over {args.size_m:g} m ({cell_m:.3f} m cells), sketch {args.sketch_px} px",
          flush=True)

    results: dict = {"machine": {"cpus": os.cpu_count(), "affinity": len(os.sched_getaffinity(0)), "python": platform.python_version(),
                                 "load_avg_start": [round(v, 2) for v in os.getloadavg()]},
                     "grid": [n, n], "tile_resolution": r, "size_m": args.size_m, "cell_m": cell_m}
    base_dir = out / "one-tile"
    shutil.rmtree(base_dir, ignore_errors=True)
    print(f"baseline: one tile's compile (`sketch` of {tile_m:g} m at R {r}) ...", flush=True)
    results["one_tile"] = measured(["sketch", str(one), "-o", str(base_dir), "--view", "top", "--size-m", str(tile_m),
                                    "--heightmap-resolution", str(r), "--quiet"], out / "one-tile.log")
    print(f"  {results['one_tile']}", flush=True)
    shutil.rmtree(base_dir, ignore_errors=True)

    worlds = {}
    for w in args.workers:
        world = out / f"world-w{w}"
        shutil.rmtree(world, ignore_errors=True)
        timings = out / f"world-w{w}.json"
        print(f"world on {w} worker(s) ...", flush=True)
        m = measured(["sketch", str(big), "-o", str(world), "--view", "top", "--size-m", str(args.size_m),
                      "--tiles", f"{n}x{n}", "--tile-resolution", str(r), "--workers", str(w), "--timings", str(timings)],
                     out / f"world-w{w}.log")
        run = json.loads(timings.read_text())
        tile_s = sorted(run["tile_s"].values())
        m.update({"plan_s": round(run["timings_s"]["plan"], 2), "cluster_s": round(run["timings_s"].get("cluster", 0.0), 2),
                  "tiles_s": round(run["timings_s"]["tiles"], 2),
                  "publish_s": round(run["timings_s"]["publish"], 2), "tile_s_median": round(float(np.median(tile_s)), 3),
                  "tile_s_mean": round(float(np.mean(tile_s)), 3), "tile_s_max": round(tile_s[-1], 3),
                  "bytes": sum(p.stat().st_size for p in world.rglob("*") if p.is_file())})
        m["memory_vs_one_tile"] = round(m["peak_rss_mb"] / results["one_tile"]["peak_rss_mb"], 2)
        worlds[w] = tree_digest(world)
        results[f"world_w{w}"] = m
        print(f"  {m}", flush=True)
        if not args.keep and w != args.workers[-1]:
            shutil.rmtree(world, ignore_errors=True)
    results["identical_across_workers"] = len(set(worlds.values())) == 1
    if 1 in args.workers and 2 in args.workers:
        a, b = results["world_w1"], results["world_w2"]
        results["speedup_1_to_2"] = {"wall": round(a["wall_s"] / b["wall_s"], 2), "tiles": round(a["tiles_s"] / b["tiles_s"], 2)}
    print("scheduler overhead ...", flush=True)
    results["scheduler"] = scheduler_overhead()
    results["projection_64x64_on_16"] = project(results, n)
    results["machine"]["load_avg_end"] = [round(v, 2) for v in os.getloadavg()]
    (out.parent / "large-world.json").write_text(json.dumps(results, indent=2) + "\n")
    doc = Path(args.doc) if args.doc else out.parent / "benchmarks-large-worlds.md"
    doc.write_text(markdown(results, args))
    print(f"wrote {out.parent / 'large-world.json'} and {doc}")
    if not args.keep:
        for w in args.workers:
            shutil.rmtree(out / f"world-w{w}", ignore_errors=True)
    return 0


def project(res: dict, n: int) -> dict:
    """A 64 x 64 world of the same tiles on 16 one-worker machines: the serial plan,
    the tiles spread over 16 workers (per-tile cost measured on one worker, where no
    other worker competed for the cores), the scheduler's per-task overhead, and the
    publish (which hashes and seam-checks every tile: it scales with the tiles)."""
    w1 = res.get("world_w1") or res[f"world_w{min(int(k.split('w')[-1]) for k in res if k.startswith('world_w'))}"]
    tiles = 64 * 64
    per_tile = w1["tile_s_median"]
    overhead = res["scheduler"]["per_task_s"]
    plan = w1["plan_s"]  # the layout grid is capped at 2049 a side: the same for a larger world
    publish = w1["publish_s"] / (n * n) * tiles
    waves = math.ceil(tiles / 16)
    total = plan + waves * per_tile + tiles * overhead + publish
    return {"tiles": tiles, "machines": 16, "per_tile_s": per_tile, "waves": waves, "plan_s": plan,
            "scheduler_s": round(tiles * overhead, 1), "publish_s": round(publish, 1), "total_s": round(total, 1),
            "total_min": round(total / 60, 1)}


def markdown(res: dict, args) -> str:
    n = res["grid"][0]
    lines = [
        "# Benchmarks: large worlds on Dask",
        "",
        f"Generated by `bench/large_world.py` (`make bench`): an {n} x {n} world of {res['tile_resolution']}^2 tiles "
        f"({n * (res['tile_resolution'] - 1) + 1}^2 heights, {res['size_m']:g} x {res['size_m']:g} m at "
        f"{res['cell_m']:.3f} m) from one {args.sketch_px} px sketch (`synth.sketches` river village, top view), "
        f"every build a separate `sketch2scene` process. Machine: {res['machine']['affinity']} cores, load average "
        f"{res['machine']['load_avg_start'][0]} at the start and {res['machine']['load_avg_end'][0]} at the end "
        "(the cores are shared: absolute seconds are noisy, ratios within this run less so).",
        "",
        "| build | wall s | plan s | cluster start s | tiles s | publish s | s per tile (median) | peak RSS MB (all processes) | vs one tile |",
        "|---|---|---|---|---|---|---|---|---|",
        f"| one tile: `sketch` of {res['size_m'] / n:g} m at R {res['tile_resolution']} (baseline) | "
        f"{res['one_tile']['wall_s']} | | | | | | {res['one_tile']['peak_rss_mb']} | 1.00 |",
    ]
    for k in sorted(k for k in res if k.startswith("world_w")):
        m = res[k]
        lines.append(f"| world, {k.split('w')[-1]} worker(s) | {m['wall_s']} | {m['plan_s']} | {m['cluster_s']} | {m['tiles_s']} | "
                     f"{m['publish_s']} | {m['tile_s_median']} | {m['peak_rss_mb']} (processes: {m['rss_mb_at_peak']}) | "
                     f"{m['memory_vs_one_tile']} |")
    lines += ["", f"Worlds byte-identical across worker counts: **{res['identical_across_workers']}**."]
    if "speedup_1_to_2" in res:
        s = res["speedup_1_to_2"]
        lines.append(f"Speed-up from 1 to 2 workers: **{s['tiles']}x** on the tile phase, {s['wall']}x end to end "
                     "(the plan and the publish are serial).")
    p = res["projection_64x64_on_16"]
    lines += [
        "",
        "## Projection: a 64 x 64 world on 16 machines",
        "",
        f"Scheduler overhead, measured: {res['scheduler']['per_task_s'] * 1000:.2f} ms per task ({res['scheduler']['tasks']} "
        "no-op tasks on a local 2-worker cluster).",
        "",
        f"{p['tiles']} tiles / 16 workers = {p['waves']} waves x {p['per_tile_s']} s per tile (median, measured on one worker) "
        f"+ plan {p['plan_s']} s (serial; the layout grid is capped at 2049 a side, so it does not grow with the world, "
        f"but the objects do: placements grow with the area) + scheduler {p['scheduler_s']} s + publish {p['publish_s']} s "
        f"(hashes and seam checks, serial, scaled from this run) = **{p['total_s']} s ({p['total_min']} min)**.",
        "",
        "Assumptions: one worker per machine, a shared file system that writes as fast as this disk, tiles as cheap "
        "as these (the sketch's content per tile is similar). Not measured: network transfer of the coarse layout to "
        "each machine (tens of MB, once per worker) and a file system's latency.",
        "",
    ]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    sys.exit(main())
