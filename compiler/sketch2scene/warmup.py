"""Compile (and cache) the numba kernels ahead of the first real build: a small
synthetic scene and a small sketch through the whole pipeline, in a temporary
folder. `make` runs it right after installing; later runs load the cached kernels.
python -m sketch2scene.warmup"""
from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path


def warm_up(quiet: bool = False) -> float:
    """Seconds it took (a few when the kernels are already cached)."""
    from .progress import StageProgress

    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="s2s-warmup-") as tmp, StageProgress(quiet) as progress:
        progress("import")
        from .bundle.writer import serialize
        from .defaults import SketchOptions, sketch_resolutions
        from .pipeline import compile_folder
        from .sketch.build import compile_sketch
        from .sketch.files import load_sketch
        from .synth.render import synthesize
        from .synth.sketches import save_sketch
        from .synth.world import SynthOptions

        progress("synthetic")
        synthesize(Path(tmp) / "scene", SynthOptions(size_px=256, seed=0))
        serialize(compile_folder(Path(tmp) / "scene", on_stage=progress).bundle)
        progress("sketch")
        save_sketch(Path(tmp) / "sketch.png", "river_village", 256, 0, True)
        grid, render = sketch_resolutions(100.0)
        opts = SketchOptions(terrain_size_m=100.0, grid_resolution=grid, render_px=render)
        serialize(compile_sketch(load_sketch(Path(tmp) / "sketch.png", opts), opts, on_stage=progress).compile.bundle)
    return time.perf_counter() - t0


def main() -> int:
    """python -m sketch2scene.warmup: compile and cache the kernels, saying how long it took."""
    print("sketch2scene: compiling the numba kernels once (cached for every later run) ...", flush=True)
    secs = warm_up()
    print(f"sketch2scene: kernels ready ({secs:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
