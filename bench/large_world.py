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
import resource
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


LOAD_SAMPLE_S = 2.0  # os.getloadavg is sampled this often during each build


def _env() -> dict:
    return {**os.environ, "PYTHONPATH": str(ROOT / "compiler") + os.pathsep + os.environ.get("PYTHONPATH", "")}


def load_summary(samples: list[float]) -> dict:
    """The 1-minute load averages sampled during a build: count, min, median, max."""
    if not samples:
        return {"samples": 0}
    return {"samples": len(samples), "min": round(min(samples), 2), "median": round(float(np.median(samples)), 2),
            "max": round(max(samples), 2)}


def measured(argv: list[str], log: Path) -> dict:
    """Run the CLI; wall seconds, the peak of its process tree's summed RSS (MB) and
    the machine's 1-minute load average sampled while it ran."""
    env = _env()
    t0 = time.perf_counter()
    ru0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    loads: list[float] = []
    last_load = -LOAD_SAMPLE_S
    with open(log, "w") as fh:
        proc = subprocess.Popen([sys.executable, "-c", CLI, *argv], stdout=fh, stderr=subprocess.STDOUT, env=env)
        top = psutil.Process(proc.pid)
        peak, peak_procs, each = 0, 0, []
        while proc.poll() is None:
            if time.perf_counter() - last_load >= LOAD_SAMPLE_S:
                last_load = time.perf_counter()
                loads.append(os.getloadavg()[0])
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
    ru1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    # CPU of the build's processes that were reaped (the workers by their nannies,
    # the nannies and the client by this process).
    cpu = (ru1.ru_utime - ru0.ru_utime) + (ru1.ru_stime - ru0.ru_stime)
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(argv)} failed ({proc.returncode}); see {log}:\n{log.read_text()[-3000:]}")
    return {"wall_s": round(wall, 2), "cpu_s": round(cpu, 2), "peak_rss_mb": round(peak / 2**20, 1), "processes_at_peak": peak_procs,
            "rss_mb_at_peak": [round(v / 2**20) for v in each],  # the build's process first, then its children
            "load_1min": load_summary(loads), "load_1min_samples": [round(v, 2) for v in loads]}


def warm_up() -> float:
    """Compile (or load) the numba kernels in a process of its own before anything is
    measured, so the baseline does not pay for the JIT that the world's later
    processes find cached. Seconds it took."""
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", "from sketch2scene.warmup import warm_up; warm_up(True)"], env=_env(), check=True,
                   stdout=subprocess.DEVNULL)
    return round(time.perf_counter() - t0, 2)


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


def _synthetic_tile(spec, index) -> "object":
    """Tile `index` of a synthetic world whose every value is a function of its global
    vertex or texel indices: neighbours share their edge vertices bit for bit, splat
    weights sum to 255, and integer hash noise keeps the files from compressing away."""
    from sketch2scene.bundle.tiles import TileData

    i, j = index
    r, a, d, n_layers = spec.heightmap_resolution, spec.alphamap_resolution, spec.detail_resolution, len(spec.layers)

    def noise(u, v, bits):
        return ((u * 73856093) ^ (v * 19349663)) % (1 << bits)

    vj, vi = np.mgrid[0:r, 0:r].astype(np.int64)
    gi, gj = vi + i * (r - 1), vj + j * (r - 1)
    smooth = 0.5 + 0.3 * np.sin(gi / 700.0) * np.cos(gj / 900.0)
    heights = (smooth * 60000).astype(np.int64) + noise(gi, gj, 8)
    tj, ti = np.mgrid[0:a, 0:a].astype(np.int64)
    ui, uj = ti + i * a, tj + j * a
    raw = np.stack([np.sin(ui / (300.0 + 40 * k) + k) * np.cos(uj / (350.0 + 30 * k)) + 1.0 for k in range(n_layers)], axis=-1)
    raw = raw + noise(ui, uj, 4)[..., None] / 64.0
    w = np.floor(raw / raw.sum(axis=-1, keepdims=True) * 255).astype(np.int64)
    w[..., 0] += 255 - w.sum(axis=-1)
    dj, di = np.mgrid[0:d, 0:d].astype(np.int64)
    details = {x.name: (noise(di + i * d, dj + j * d, 3) % (x.max_per_cell + 1)).astype(np.uint8) for x in spec.details}
    return TileData(index, heights.astype(np.uint16), w.astype(np.uint8), details)


def publish_scaling(r: int, grids=(2, 4), repeats: int = 2) -> dict:
    """Seconds of the publish (bundle.tiles.write_world, in this process) of synthetic
    worlds of N x N tiles of R^2 (8 layers, one detail layer, the example assets), for
    each N in `grids`, two ways in the same run: `records` (what a build does: tile
    records as the tasks returned them, so publish checks them and their files'
    fingerprints, reading no tile file) and `reread` (records without the fingerprint:
    every tile file hashed and decoded, at the seam check and again at the world's
    validation, as every publish did before the records carried the edges). Fits
    seconds = fixed + per_tile x tiles to each way (least squares over the grids)."""
    import dataclasses
    import tempfile

    sys.path.insert(0, str(ROOT / "compiler"))
    from sketch2scene.bundle import tiles as T
    from sketch2scene.examples import example_bundle

    base, _ = T.split_bundle(example_bundle(seed=0, n_layers=8, n_trees=0, n_prefabs=0), (2, 2))
    out: dict = {"tile_resolution": r, "layers": 8, "grids": []}
    for n in grids:
        spec = dataclasses.replace(base, tile_count=(n, n), heightmap_resolution=r, alphamap_resolution=r - 1,
                                   detail_resolution=(r - 1) // 4, size_m=(0.4 * (r - 1) * n, 100.0, 0.4 * (r - 1) * n),
                                   trees=[], prefabs=[], water=[])
        with tempfile.TemporaryDirectory(prefix="s2s-publish-") as tmp:
            build = Path(tmp) / "world"
            build.mkdir()
            records = [T.write_tile(build, spec, _synthetic_tile(spec, ix)) for ix in spec.indices()]
            times: dict = {"records": [], "reread": []}
            T.write_world(build, spec, records)  # not timed: the schemas and validators load on the first call
            for _ in range(repeats):
                for way in ("records", "reread"):
                    got = records if way == "records" else [T.public_record(x) for x in records]
                    t0 = time.perf_counter()
                    T.write_world(build, spec, got)
                    times[way].append(round(time.perf_counter() - t0, 3))
        out["grids"].append({"tiles": n * n, "publish_s": times, "load_1min": round(os.getloadavg()[0], 2)})
    for way in ("records", "reread"):
        xs = np.array([g["tiles"] for g in out["grids"]], float)
        ys = np.array([min(g["publish_s"][way]) for g in out["grids"]], float)
        per_tile, fixed = np.polyfit(xs, ys, 1) if len(xs) > 1 else (ys[0] / xs[0], 0.0)
        out[way] = {"per_tile_s": round(float(per_tile), 5), "fixed_s": round(float(fixed), 3)}
    return out


def source_commit() -> str | None:
    """The commit of the tree that is measured (None outside a git checkout)."""
    try:
        got = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True, text=True)
    except OSError:
        return None
    return got.stdout.strip() or None


def idle_worker_rss_mb() -> float:
    """RSS (MB) of a worker process of a 1-worker LocalCluster after the imports a
    tile task needs (schedule.warm_worker) and before any tile: the floor every
    worker costs, whatever the tile."""
    sys.path.insert(0, str(ROOT / "compiler"))
    from sketch2scene.tiles.schedule import connect, warm_worker

    c = connect(1)
    try:
        c.client.run(warm_worker)
        got = c.client.run(lambda: psutil.Process().memory_info().rss)
    finally:
        c.close()
    return round(max(got.values()) / 2**20, 1)


def redoc(args) -> int:
    """Rewrite the markdown from <out>/large-world.json (measuring the idle worker's
    RSS first if the run did not)."""
    path = Path(args.results) if args.results else Path(args.out) / "large-world.json"
    results = json.loads(path.read_text())
    if args.measure_publish:
        # Measured now, on the tree checked out now; the builds above stay as the full run measured them.
        print(f"publish alone at R {results['tile_resolution']} ...", flush=True)
        results["publish_scaling"] = {**publish_scaling(results["tile_resolution"]), "source": source_commit(),
                                      "measured_utc": time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime()),
                                      "load_avg": [round(v, 2) for v in os.getloadavg()]}
        results["projection_64x64_on_16"] = project(results, results["grid"][0])
        path.write_text(json.dumps(results, indent=2) + "\n")
    if "idle_worker_rss_mb" not in results:
        results["idle_worker_rss_mb"] = idle_worker_rss_mb()
        results["idle_worker_measured_after_the_run"] = True
        path.write_text(json.dumps(results, indent=2) + "\n")
    doc = Path(args.doc) if args.doc else path.parent / "benchmarks-large-worlds.md"
    doc.write_text(markdown(results, args))
    print(f"wrote {doc} from {path}")
    return 0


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
    ap.add_argument("--redoc", action="store_true", help="only rewrite the markdown from <out>/large-world.json")
    ap.add_argument("--results", help="with --redoc: the results JSON to read (default <out>/large-world.json)")
    ap.add_argument("--measure-publish", action="store_true",
                    help="with --redoc: measure the publish alone now (publish_scaling), store it and re-project")
    args = ap.parse_args(argv)
    if args.redoc:
        return redoc(args)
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
                     "grid": [n, n], "tile_resolution": r, "size_m": args.size_m, "cell_m": cell_m,
                     "workers": list(args.workers), "started_utc": time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime()),
                     "source": source_commit()}
    doc = Path(args.doc) if args.doc else out.parent / "benchmarks-large-worlds.md"

    def save() -> None:
        # After every phase: a run cut short still leaves what it measured, marked so.
        results["machine"]["load_avg_now"] = [round(v, 2) for v in os.getloadavg()]
        (out.parent / "large-world.json").write_text(json.dumps(results, indent=2) + "\n")
        doc.write_text(markdown(results, args))

    print("warm-up (numba kernels compiled or loaded, not measured) ...", flush=True)
    results["warm_up_s"] = warm_up()
    base_dir = out / "one-tile"
    shutil.rmtree(base_dir, ignore_errors=True)
    print(f"baseline: one tile's compile (`sketch` of {tile_m:g} m at R {r}) ...", flush=True)
    results["one_tile"] = measured(["sketch", str(one), "-o", str(base_dir), "--view", "top", "--size-m", str(tile_m),
                                    "--heightmap-resolution", str(r), "--quiet"], out / "one-tile.log")
    print(f"  {results['one_tile']}", flush=True)
    shutil.rmtree(base_dir, ignore_errors=True)
    save()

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
        save()
        if not args.keep and w != args.workers[-1]:
            shutil.rmtree(world, ignore_errors=True)
    results["identical_across_workers"] = len(set(worlds.values())) == 1 if len(worlds) > 1 else None
    if 1 in args.workers and 2 in args.workers:
        a, b = results["world_w1"], results["world_w2"]
        results["speedup_1_to_2"] = {"wall": round(a["wall_s"] / b["wall_s"], 2), "tiles": round(a["tiles_s"] / b["tiles_s"], 2)}
    print("scheduler overhead, an idle worker's memory ...", flush=True)
    results["scheduler"] = scheduler_overhead()
    results["idle_worker_rss_mb"] = idle_worker_rss_mb()
    print("publish alone, from tile records and re-reading every tile ...", flush=True)
    results["publish_scaling"] = {**publish_scaling(r), "source": source_commit(),
                                  "measured_utc": time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime())}
    results["projection_64x64_on_16"] = project(results, n)
    results["machine"]["load_avg_end"] = [round(v, 2) for v in os.getloadavg()]
    results["complete"] = True
    save()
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
    out = {"tiles": tiles, "machines": 16, "per_tile_s": per_tile, "waves": waves, "plan_s": plan,
           "scheduler_s": round(tiles * overhead, 1), "publish_s": round(publish, 1), "total_s": round(total, 1),
           "total_min": round(total / 60, 1)}
    ps = res.get("publish_scaling")
    if ps:
        # The publish from tile records: its fixed part and its per-tile slope, measured alone (publish_scaling);
        # the re-reading publish measured in the same run gives the ratio.
        rec, rr = ps["records"], ps["reread"]
        pub = max(0.0, rec["fixed_s"] + rec["per_tile_s"] * tiles)
        old = max(0.0, rr["fixed_s"] + rr["per_tile_s"] * tiles)
        total_rec = plan + waves * per_tile + tiles * overhead + pub
        out.update(publish_records_s=round(pub, 1), publish_reread_s=round(old, 1),
                   total_records_s=round(total_rec, 1), total_records_min=round(total_rec / 60, 1))
    return out


def _load(m: dict) -> str:
    ld = m.get("load_1min") or {}
    if not ld.get("samples"):
        return "not sampled"
    return f"{ld['min']} / {ld['median']} / {ld['max']} ({ld['samples']} samples)"


def markdown(res: dict, args) -> str:
    n = res["grid"][0]
    r = res["tile_resolution"]
    cores = res["machine"]["affinity"]
    worlds = [k for k in sorted(res) if k.startswith("world_w")]
    missing = []
    if "one_tile" not in res:
        missing.append("the baseline (one tile's compile)")
    missing += [f"the world on {w} worker(s)" for w in res.get("workers", []) if f"world_w{w}" not in res]
    if "scheduler" not in res:
        missing.append("the scheduler's overhead and the projection")
    lines = [
        "# Benchmarks: large worlds on Dask",
        "",
        f"Generated by `bench/large_world.py` (`make bench`), started {res.get('started_utc', '?')} UTC: an {n} x {n} world "
        f"of {r}^2 tiles ({n * (r - 1) + 1}^2 heights, {res['size_m']:g} x {res['size_m']:g} m at {res['cell_m']:.3f} m) from "
        f"one {args.sketch_px} px sketch (`synth.sketches` river village, top view), every build a separate `sketch2scene` "
        "process (the command line, as a user runs it), after a warm-up run that compiles or loads the numba kernels "
        f"(not measured, {res.get('warm_up_s', '?')} s)." + (f" Tree measured: {res['source']}." if res.get("source") else ""),
        "",
    ]
    if missing:
        lines += [f"**Incomplete run: not measured: {'; '.join(missing)}.** What is below is what the run measured "
                  "before it was stopped.", ""]
    lines += [
        "## The machine and its load",
        "",
        f"{cores} cores, shared with other builds and test runs while this ran: the 1-minute load average was "
        f"{res['machine']['load_avg_start'][0]} at the start and "
        f"{res['machine'].get('load_avg_end', res['machine'].get('load_avg_now', ['?']))[0]} at the end; during each build "
        f"it was sampled every {LOAD_SAMPLE_S:g} s (`os.getloadavg`, min / median / max in the table). A load above {cores} "
        "means more runnable processes than cores: a build then gets only a share of the cores, so absolute seconds are "
        "inflated and noisy, and ratios within this run are what to read.",
        "",
        "| build | wall s | CPU s | load (1 min) min / median / max | plan s | cluster start s | tiles s | publish s "
        "| s per tile (median) | peak RSS MB (all processes) | vs one tile |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    if "one_tile" in res:
        b = res["one_tile"]
        lines.append(f"| one tile: `sketch` of {res['size_m'] / n:g} m at R {r} (baseline) | {b['wall_s']} | {b.get('cpu_s', '')} | "
                     f"{_load(b)} | | | | | | {b['peak_rss_mb']} | 1.00 |")
    for k in worlds:
        m = res[k]
        lines.append(f"| world, {k.split('w')[-1]} worker(s) | {m['wall_s']} | {m.get('cpu_s', '')} | {_load(m)} | {m['plan_s']} | "
                     f"{m['cluster_s']} | {m['tiles_s']} | {m['publish_s']} | {m['tile_s_median']} | "
                     f"{m['peak_rss_mb']} (processes: {m['rss_mb_at_peak']}) | {m.get('memory_vs_one_tile', '')} |")
    lines += ["", "CPU s: user + system seconds of the build's processes (the workers included)."]
    if worlds and "one_tile" in res:
        base = res["one_tile"]["peak_rss_mb"]
        lines += ["", "**Memory** (target: the world's peak within 2x of one tile's compile; the peak is the summed RSS "
                      "of the client, the scheduler, the nannies and every worker, sampled every 0.1 s):", ""]
        for k in worlds:
            m = res[k]
            w = int(k.split("w")[-1])
            procs = m["rss_mb_at_peak"]
            client, workers = procs[0], sorted(procs[1:], reverse=True)[:w]
            verdict = "met" if m["memory_vs_one_tile"] <= 2.0 else "NOT met"
            lines.append(f"- {w} worker(s): {m['peak_rss_mb']} MB = **{m['memory_vs_one_tile']}x** one tile's {base} MB, "
                         f"target **{verdict}**. At the peak the client held {client} MB and the largest "
                         f"{'worker' if w == 1 else 'workers'} {', '.join(str(v) for v in workers)} MB "
                         f"({round(max(workers) / base, 2)}x one tile's compile each).")
        idle = res.get("idle_worker_rss_mb")
        lines += ["", "Each process stays below one tile's compile: a worker holds one tile's arrays and the coarse "
                      "layout, the client the plan and, at publish, one tile at a time. The sum grows with the workers "
                      "on one machine (client + N workers), so on this machine the 2x target holds for one worker and "
                      "not for two; on a cluster each machine runs its own worker and holds about one worker's share."
                  + (f" An idle worker, after the imports a tile needs and before any tile, is {idle} MB"
                     + (" (measured after the run, on the same machine)" if res.get("idle_worker_measured_after_the_run") else "")
                     + ": most of a worker's memory is the interpreter and its libraries, not the tile."
                     if idle else "")]
    if res.get("identical_across_workers") is not None:
        lines += ["", f"Worlds byte-identical across worker counts: **{res['identical_across_workers']}**."]
    if "speedup_1_to_2" in res:
        s = res["speedup_1_to_2"]
        a, b2 = res["world_w1"], res["world_w2"]
        lines += ["", f"**Speed-up from 1 to 2 workers: {s['tiles']}x on the tile phase, {s['wall']}x end to end** (the plan "
                      "and the publish are serial). " + ("It is below 2, and " if s["tiles"] < 2 else "It ") + "is not the speed-up 2 free cores would give: the median load "
                      f"was {a.get('load_1min', {}).get('median', '?')} during the 1-worker build and "
                      f"{b2.get('load_1min', {}).get('median', '?')} during the 2-worker one, on {cores} cores, so the second "
                      "worker mostly competed with the other builds for the same cores instead of adding one. The "
                      f"median seconds per tile went from {a['tile_s_median']} on 1 worker to {b2['tile_s_median']} on 2, "
                      f"and the build's processes used {a.get('cpu_s', 0) / a['wall_s']:.2f} cores on average on 1 worker "
                      f"and {b2.get('cpu_s', 0) / b2['wall_s']:.2f} on 2 (CPU seconds / wall seconds): the second worker "
                      "got no more CPU for the build, only split it. The tiles are independent tasks with no data exchanged "
                      "between them, so on idle cores or separate machines the tile phase scales with the workers "
                      "until the serial plan and publish dominate (the projection below)."]
    if "projection_64x64_on_16" in res:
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
            f"(hashes and seam checks, serial, scaled from this run by the tile count) = **{p['total_s']} s ({p['total_min']} min)**.",
            "",
            f"The serial publish is {p['publish_s'] / p['total_s']:.0%} of that: the client reads every tile for the seam "
            "and splat checks, then validates the whole world, which reads and hashes every file again"
            + (" (the publish of the tree this run measured)." if "publish_scaling" in res else
               ". Checking each tile's hashes and decoding its splat in the tile's own task, with only the edges sent "
               "to the client, would take most of it off the serial path; that is not built."),
            "",
            "Assumptions: one worker per machine, each as fast as one worker here (the per-tile cost was measured on "
            "this loaded machine, so it is if anything pessimistic for idle machines); tiles as costly as these (the "
            "sketch's content per tile is similar); a shared file system that writes and reads as fast as this disk; "
            "the publish stays serial in the client (as measured here). Not "
            "measured: network transfer of the coarse layout to each machine (tens of MB, once per worker), a file "
            "system's latency, and a plan of a 64 x 64 world's objects (the plan here is of an 8 x 8 world's sketch).",
        ]
        ps = res.get("publish_scaling")
        if ps and "publish_records_s" in p:
            rows = " ".join(f"{g['tiles']} tiles: {min(g['publish_s']['records'])} s from records, "
                            f"{min(g['publish_s']['reread'])} s re-reading (load {g['load_1min']});" for g in ps["grids"])
            lines += [
                "",
                "### Publish from tile records",
                "",
                f"Measured separately{' on ' + ps['measured_utc'] + ' UTC' if ps.get('measured_utc') else ''}"
                f"{' from commit ' + ps['source'] if ps.get('source') else ''}, not in the builds above: since then each "
                "tile task writes its file hashes and its edges (height rows, splat edges, detail maxima) into its tile.json, "
                "and publish checks the seams and validates the world from those records, reading no tile file whose size, "
                "mtime and inode are those taken when its task wrote it (`bundle.tiles._check_tiles`). "
                f"`publish_scaling` times `write_world` alone in one process on synthetic worlds of {ps['tile_resolution']}^2 "
                f"tiles ({ps['layers']} layers, one detail layer), both ways in the same run: {rows} fitted, "
                f"{ps['records']['fixed_s']} s + {ps['records']['per_tile_s'] * 1000:.2f} ms per tile from records against "
                f"{ps['reread']['fixed_s']} s + {ps['reread']['per_tile_s'] * 1000:.2f} ms per tile re-reading.",
                "",
                f"For 64 x 64 tiles that is a publish of **{p['publish_records_s']} s from records** against "
                f"{p['publish_reread_s']} s re-reading, in the same run. The re-reading figure is far below the "
                f"{p['publish_s']} s the build run's own publish gives scaled by the tile count: these synthetic tiles are "
                "not the sketch's (their content, files and the machine's load differ, and they carry no trees or prefabs), "
                "so read the ratio within this run, not the absolute re-reading seconds. What a record costs depends on "
                "R and the layer count, not on what the tile files hold, so the record figure is the one carried into "
                f"the projection: plan {p['plan_s']} s + {p['waves']} waves x {p['per_tile_s']} s + scheduler "
                f"{p['scheduler_s']} s + publish {p['publish_records_s']} s = **{p['total_records_s']} s "
                f"({p['total_records_min']} min)**, against {p['total_min']} min above. Not in it: the validation of a "
                "64 x 64 world's placements (it grows with the objects, so with the area, and these worlds have none). "
                "The per-tile part that is left grows with the tile count: each tile's record is read and parsed twice "
                "(the seam check, the validation), its files stat'ed, and the manifest, which lists every tile file, is "
                "schema-checked; none of it decodes or hashes a tile file.",
            ]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    sys.exit(main())
