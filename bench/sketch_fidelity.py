"""Layout fidelity of `sketch2scene sketch` on the sketches drawn by code, as a
markdown table (the cases and seeds of tests/sketch/test_fidelity.py); with
--both, each cell is "direct / via image", both routes in the same run.

    .venv/bin/python bench/sketch_fidelity.py [--both]
"""
from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

from sketch2scene.defaults import SketchOptions
from sketch2scene.sketch.build import compile_sketch
from sketch2scene.sketch.files import load_sketch
from sketch2scene.synth.sketches import KINDS, save_sketch

CASES = [(kind, rough, "iso") for kind in KINDS for rough in (False, True)] + [("lake_town", True, "top"), ("crossroads", False, "top")]
ROLES = ("water", "road", "building", "tree")


def main() -> int:
    routes = ("direct", "via image") if "--both" in sys.argv else ("direct",)
    print("| sketch | drawing | view | " + " | ".join(ROLES) + " | time |")
    print("|---|---|---|" + "---|" * (len(ROLES) + 1))
    for kind, rough, view in CASES:
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "sketch.png"
            save_sketch(path, kind, 512, seed=7 if rough else 0, rough=rough)
            got, secs = {}, []
            for route in routes:
                opts = SketchOptions(view=view, seed=3, via_image=route == "via image")
                t0 = time.perf_counter()
                got[route] = compile_sketch(load_sketch(path, opts), opts).fidelity
                secs.append(time.perf_counter() - t0)
            cells = [" / ".join(f"{got[r][role]['iou']:.3f}" for r in routes) if role in got[routes[0]] else "-"
                     for role in ROLES]
            print(f"| {kind} | {'rough' if rough else 'clean'} | {view} | " + " | ".join(cells)
                  + " | " + " / ".join(f"{t:.1f} s" for t in secs) + " |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
