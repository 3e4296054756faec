"""Heightmap RMSE against the occlusion gap factor (TerrainOptions.occlusion_gap_factor)
on synthetic worlds: how its default was chosen.

    .venv/bin/python bench/gap_sweep.py SIZE_PX SEED [SEED ...]

Prints, per world, RMSE / height range over land vertices for each factor. Scenes
and bundles are cached under build/gap-sweep/.
"""
from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from baselines import _inputs  # noqa: E402

FACTORS = [2.5, 3.0, 3.5, 4.0, 5.0, 6.0]


def main() -> int:
    from sketch2scene.bundle.writer import serialize, write_files
    from sketch2scene.defaults import TerrainOptions
    from sketch2scene.pipeline import compile_folder
    from sketch2scene.synth.evaluate import _gt_sampler, load_truth
    from sketch2scene.synth.render import synthesize
    from sketch2scene.synth.world import SynthOptions
    from sketch2scene.terrain.compile import reconstruct_heightfield

    size = int(sys.argv[1])
    for seed in (int(s) for s in sys.argv[2:]):
        scene_dir, bundle_dir = Path(f"build/gap-sweep/scene-{size}-{seed}"), Path(f"build/gap-sweep/bundle-{size}-{seed}")
        if not (scene_dir / "scene.json").exists():
            synthesize(scene_dir, SynthOptions(size_px=size, seed=seed))
        if not (bundle_dir / "manifest.json").exists():
            write_files(serialize(compile_folder(scene_dir).bundle), bundle_dir)
        scene, _, grid, _, _ = _inputs(scene_dir, bundle_dir)
        truth = load_truth(scene_dir)
        height, label = _gt_sampler(truth)
        xs, zs = grid.vertex_xz()
        land = label(xs, zs) != truth["classes"].index("water")
        true_m = height(xs, zs)
        cells = []
        for factor in FACTORS:
            relief = reconstruct_heightfield(scene, dataclasses.replace(TerrainOptions(), occlusion_gap_factor=factor))
            err = (relief.heights_m - true_m)[land]
            cells.append(f"{factor}: {np.sqrt(np.mean(err**2)) / np.ptp(truth['heights']):.5f}")
        print(f"{size} px seed {seed}  " + " | ".join(cells), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
