"""Layout fidelity of `sketch2scene sketch` on the sketches drawn by code, as a
markdown table (the cases and seeds of tests/sketch/test_fidelity.py).

    .venv/bin/python bench/sketch_fidelity.py
"""
from __future__ import annotations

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
    print("| sketch | drawing | view | " + " | ".join(ROLES) + " | time |")
    print("|---|---|---|" + "---|" * (len(ROLES) + 1))
    for kind, rough, view in CASES:
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "sketch.png"
            save_sketch(path, kind, 512, seed=7 if rough else 0, rough=rough)
            opts = SketchOptions(view=view, seed=3)
            t0 = time.perf_counter()
            fidelity = compile_sketch(load_sketch(path, opts), opts).fidelity
            cells = [f"{fidelity[r]['iou']:.3f}" if r in fidelity else "-" for r in ROLES]
            print(f"| {kind} | {'rough' if rough else 'clean'} | {view} | " + " | ".join(cells)
                  + f" | {time.perf_counter() - t0:.1f} s |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
