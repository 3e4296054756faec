"""Terrain accuracy on synthetic worlds with ground truth, for docs/terrain.md:

    .venv/bin/python bench/terrain_accuracy.py

Twelve 512-px scenes (seeds 0-5, camera elevations 30 and 35.264 degrees), each
compiled and compared with its truth (heights on land; the lake bed is invented).
Prints each scene's figures and the range over all of them."""
from __future__ import annotations

import sys
import tempfile
from pathlib import Path


def main() -> int:
    from sketch2scene.pipeline import compile_folder
    from sketch2scene.synth.evaluate import evaluate_terrain, load_truth
    from sketch2scene.synth.render import synthesize
    from sketch2scene.synth.world import SynthOptions

    keys = ("rmse_rel", "rmse_visible_rel", "water_iou", "splat_accuracy")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for elevation in (30.0, 35.264):
            for seed in range(6):
                scene = Path(tmp) / f"scene-{elevation}-{seed}"
                synthesize(scene, SynthOptions(size_px=512, seed=seed, elevation_deg=elevation))
                result = compile_folder(scene)
                m = evaluate_terrain(result.bundle, load_truth(scene), result.terrain.visible)
                rows.append(m)
                print(f"elevation {elevation} seed {seed}: " + ", ".join(f"{k} {m[k]:.4f}" for k in keys), flush=True)
    for k in keys:
        print(f"{k}: {min(r[k] for r in rows):.4f} .. {max(r[k] for r in rows):.4f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
