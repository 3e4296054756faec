"""Heightmap RMSE against the occlusion gap factor (TerrainOptions.occlusion_gap_factor)
on synthetic worlds: how its default was chosen.

    .venv/bin/python bench/gap_sweep.py SIZE_PX SEED [SEED ...]

Prints, per world, RMSE / height range over land vertices for each factor. Scenes
are cached under build/gap-sweep/.
"""
from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np

FACTORS = [2.5, 3.0, 3.5, 4.0, 5.0, 6.0]


def main() -> int:
    from sketch2scene.defaults import TerrainOptions
    from sketch2scene.scene.loader import load_scene
    from sketch2scene.synth.evaluate import _gt_sampler, load_truth
    from sketch2scene.synth.render import synthesize
    from sketch2scene.synth.world import SynthOptions
    from sketch2scene.terrain.compile import reconstruct_heightfield

    size = int(sys.argv[1])
    for seed in (int(s) for s in sys.argv[2:]):
        scene_dir = Path(f"build/gap-sweep/scene-{size}-{seed}")
        if not (scene_dir / "scene.json").exists():
            synthesize(scene_dir, SynthOptions(size_px=size, seed=seed))
        scene = load_scene(scene_dir)
        truth = load_truth(scene_dir)
        height, label = _gt_sampler(truth)
        cells = []
        for factor in FACTORS:
            relief = reconstruct_heightfield(scene, dataclasses.replace(TerrainOptions(), occlusion_gap_factor=factor))
            xs, zs = relief.grid.vertex_xz()  # the grid does not depend on the factor
            land = label(xs, zs) != truth["classes"].index("water")
            err = (relief.heights_m - height(xs, zs))[land]
            cells.append(f"{factor}: {np.sqrt(np.mean(err**2)) / np.ptp(truth['heights']):.5f}")
        print(f"{size} px seed {seed}  " + " | ".join(cells), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
