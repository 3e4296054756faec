"""Speed of `sketch2scene sketch` by route and terrain size, in one process (warm:
a first build compiles the numba kernels and reads the catalogs; each build then
reads the sketch and writes its bundle, as `sketch --watch` does), and the gaps between the progress
lines of a large build read from its stderr as they come.

    .venv/bin/python bench/sketch_speed.py [--sizes 200 400 1000] [--via-sizes 200 400]
    .venv/bin/python bench/sketch_speed.py --baseline OLD/compiler --sizes 200 1000 [--rounds 3]

Reports seconds and ratios against the image route (the route every build took
before the direct one) measured in the same run, and seconds per hectare. With
--baseline (the compiler/ folder of another checkout, e.g. `git archive REV compiler
schemas | tar -x -C OLD`), each size is built in fresh processes by the baseline and
by this tree in turn, rounds times (warmed by a 200 m build first): on a shared
machine only the ratio of two runs made side by side means much.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from sketch2scene.bundle.writer import write_bundle
from sketch2scene.defaults import SketchOptions, sketch_resolutions
from sketch2scene.sketch.build import compile_sketch
from sketch2scene.sketch.files import load_sketch

SKETCH = Path(__file__).parents[1] / "examples" / "sketches" / "river-village.png"


def build_s(size_m: float, via_image: bool) -> tuple[float, float, dict]:
    """(wall s, CPU s of this process, stage timings) of one build, from reading the
    sketch to the bundle written and validated on disk (what `sketch --watch` does on
    each change); stage "write" is the writer's share."""
    grid, render = sketch_resolutions(size_m)
    opts = SketchOptions(seed=0, prompt="a village by a river", terrain_size_m=size_m, grid_resolution=grid,
                         render_px=render, via_image=via_image)
    with tempfile.TemporaryDirectory() as tmp:
        t0, c0 = time.perf_counter(), time.process_time()
        result = compile_sketch(load_sketch(SKETCH, opts), opts)
        t1 = time.perf_counter()
        write_bundle(result.compile.bundle, Path(tmp) / "bundle")
        t2, c2 = time.perf_counter(), time.process_time()
    return t2 - t0, c2 - c0, {**result.timings_s, "write": t2 - t1}


def progress_gaps(size_m: float) -> tuple[float, float, int, float, float]:
    """(wall s, largest gap between stderr lines s, lines, seconds to the first
    line (the interpreter and imports), seconds from the last line to the exit) of
    the CLI at size_m."""
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, "-m", "sketch2scene.cli", "sketch", str(SKETCH), "-o", str(Path(tmp) / "b"),
               "--size-m", str(size_m), "--prompt", "a village by a river"]
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True, env=os.environ)
        stamps = [t0]
        for _ in proc.stderr:
            stamps.append(time.perf_counter())
        proc.wait()
        end = time.perf_counter()
        stamps.append(end)
    lines = stamps[1:-1]
    gaps = [b - a for a, b in zip(lines, lines[1:])] or [end - t0]
    return end - t0, max(gaps), len(lines), (lines[0] - t0) if lines else end - t0, (end - lines[-1]) if lines else 0.0


def _child(size_m: float) -> None:
    """One warm build in this process, printed as JSON (wall s, CPU s)."""
    import json

    build_s(200.0, False)
    wall, cpu, _ = build_s(size_m, False)
    print(json.dumps([wall, cpu]))


def compare(baseline: Path, sizes: list[float], rounds: int) -> None:
    """Wall and CPU seconds of the baseline's and this tree's builds, side by side."""
    import json
    import statistics

    here = Path(__file__).parents[1] / "compiler"
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores; medians of {rounds} fresh processes each")
    print("| size | baseline wall / CPU | this tree wall / CPU | baseline / this (wall, CPU) | this CPU s/ha |")
    print("|---|---|---|---|---|")
    for s in sizes:
        got: dict[str, list] = {"base": [], "here": []}
        for _ in range(rounds):
            for name, src in (("base", baseline), ("here", here)):
                env = {**os.environ, "PYTHONPATH": str(src)}
                out = subprocess.run([sys.executable, __file__, "--child", str(s)], env=env, capture_output=True,
                                     text=True, check=True).stdout
                got[name].append(json.loads(out.strip().splitlines()[-1]))
        (bw, bc), (hw, hc) = ([statistics.median(v[i] for v in got[n]) for i in (0, 1)] for n in ("base", "here"))
        print(f"| {s:.0f} m | {bw:.2f} s / {bc:.2f} s | {hw:.2f} s / {hc:.2f} s | {bw / hw:.2f}x, {bc / hc:.2f}x | "
              f"{hc / (s * s / 1e4):.3f} |", flush=True)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--baseline", type=Path, help="compiler/ folder of the checkout to compare with (side by side)")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--child", type=float, help=argparse.SUPPRESS)
    ap.add_argument("--sizes", type=float, nargs="+", default=[200.0, 400.0, 1000.0])
    ap.add_argument("--via-sizes", type=float, nargs="+", default=[200.0, 400.0])
    ap.add_argument("--progress-size", type=float, default=1000.0)
    ap.add_argument("--progress-only", action="store_true", help="only the CLI's progress gaps")
    args = ap.parse_args()
    if args.child is not None:
        _child(args.child)
        return 0
    if args.baseline is not None:
        compare(args.baseline, args.sizes, args.rounds)
        return 0
    if args.progress_only:
        args.sizes, args.via_sizes = [], []
    else:
        build_s(200.0, False)  # warm-up
    via = {s: build_s(s, True) for s in args.via_sizes}
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores; CPU = this process's CPU seconds")
    print("| size | grid | direct wall | direct CPU | stages (direct, wall) | via image wall / CPU | via / direct (wall, CPU) | direct CPU s/ha |")
    print("|---|---|---|---|---|---|---|---|")
    for s in args.sizes:
        t, cpu, stages = build_s(s, False)
        top = ", ".join(f"{k} {v:.1f}" for k, v in sorted(stages.items(), key=lambda kv: -kv[1])[:4])
        v = via.get(s)
        print(f"| {s:.0f} m | {sketch_resolutions(s)[0]} | {t:.2f} s | {cpu:.2f} s | {top} | "
              f"{f'{v[0]:.1f} s / {v[1]:.1f} s' if v else '-'} | {f'{v[0] / t:.1f}x, {v[1] / cpu:.1f}x' if v else '-'} | "
              f"{cpu / (s * s / 1e4):.3f} |", flush=True)
    wall, gap, lines, first, last = progress_gaps(args.progress_size)
    print(f"\nCLI at {args.progress_size:.0f} m: {wall:.1f} s, {lines} stderr lines, largest gap between them {gap:.2f} s "
          f"(first line {first:.1f} s after start: interpreter and imports; exit {last:.1f} s after the last)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
