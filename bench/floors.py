"""The rasterize, fill and splat stages alone, each timed in turn with its
memory-bandwidth floor in one process: `python bench/floors.py SCENE [ROUNDS]`.

A stage and its floor measured minutes apart on a shared machine drift apart (the
same kernel varies by 1.5x between processes here); measured back to back, round
after round, both see the same machine. Prints one JSON line: per stage the median
stage seconds, the median floor seconds and the median of the per-round ratios
(each round: the median of three calls of the stage, then of three floors).
Each round also streams STREAM_BYTES through memory (a copy far larger than any
cache), the rate at which memory, not a cache, moves bytes: a stage's bytes at that
rate are its memory-bandwidth floor where its arrays would fit in the caches.
The splat's blend and its texel pass are also timed alone, against the splat's bytes.
The stages get the inputs the compile gives them (a compile of SCENE first)."""
from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

from run import copy_floor_s, stage_bytes

STREAM_BYTES = 512 * 2**20  # read and written: 1 GiB through memory per call


def main() -> int:
    from PIL import Image

    from sketch2scene.defaults import TerrainOptions
    from sketch2scene.pipeline import compile_folder
    from sketch2scene.scene.loader import load_scene
    from sketch2scene.terrain.calibrate import calibrate_depth
    from sketch2scene.terrain.heightfield import build_slices, fill_holes, sample_bev
    from sketch2scene.terrain import kernels
    from sketch2scene.terrain.splat import blend_fields, layer_shares, splat_weights

    scene_dir = Path(sys.argv[1])
    rounds = int(sys.argv[2]) if len(sys.argv) > 2 else 7
    result = compile_folder(scene_dir)  # the inputs, and every kernel compiled or loaded
    terrain = result.terrain
    scene, opts = load_scene(scene_dir), TerrainOptions()
    cam, grid = scene.camera, terrain.grid
    water = scene.classes.index("water") if "water" in scene.classes else None
    depth, _, _ = calibrate_depth(cam, scene.depth, scene.valid, (scene.labels == water) if water is not None else None,
                               scene.depth_kind)
    slices = build_slices(cam, depth)
    xs, zs = grid.vertex_xz()
    max_gap = opts.occlusion_gap_factor * cam.level_ground_spacing_m
    bev = sample_bev(slices, cam, xs[0], zs[:, 0], max_gap)
    a = grid.resolution - 1
    shares = layer_shares(terrain.class_idx, scene.classes, grid, opts)
    blended = shares.fields.copy()
    blend_fields(blended, shares.coarse_sigma)
    stages = {
        "rasterize": lambda: sample_bev(slices, cam, xs[0], zs[:, 0], max_gap),
        "fill": lambda: fill_holes(bev.height_m, bev.visible, opts.fill_relax_iterations),
        "splat": lambda: splat_weights(terrain.class_idx, scene.classes, grid, a, opts),
        # Not a stage: the splat's blend alone (OpenCV's Gaussian of its layer fields),
        # against the splat's bytes: how much of the splat's floor its blur takes by
        # itself. In place, so the fields blur further each call: the cost does not
        # depend on the values.
        "splat_blend": lambda: blend_fields(shares.fields, shares.coarse_sigma),
        # Nor this: the splat's last step alone, blended fields -> quantized texels.
        "splat_texels": lambda: kernels.texel_splat(blended, shares.block, grid.resolution,
                                                    np.zeros((a, a, len(blended)), np.uint8)),
    }
    layers = len(stages["splat"]().categories)
    w, h = Image.open(scene_dir / "basemap.png").size
    nbytes = stage_bytes(w * h, grid.resolution, a, layers)
    nbytes["splat_blend"] = nbytes["splat_texels"] = nbytes["splat"]
    times: dict[str, list[tuple[float, float]]] = {k: [] for k in stages}
    stream_gbps: list[float] = []
    # Memory this VM's guest has not touched yet costs a host fault per page on
    # first use (a 560 MB floor took 0.84 s once, 0.085 s right after): in each
    # round a stage and its floor run three times each, the median kept, so both
    # write fresh arrays into memory already recycled, as in a steady compile.
    for _ in range(rounds):
        stream_gbps.append(2 * STREAM_BYTES / copy_floor_s(STREAM_BYTES, STREAM_BYTES, repeats=3) / 1e9)
        for name, stage in stages.items():
            t_stage = []
            for _ in range(3):
                t0 = time.perf_counter()
                out = stage()
                t_stage.append(time.perf_counter() - t0)
                del out
            times[name].append((float(np.median(t_stage)), copy_floor_s(*nbytes[name], repeats=3)))
    report = {name: {"stage_s": float(np.median([s for s, _ in v])), "floor_s": float(np.median([f for _, f in v])),
                     "ratio": float(np.median([s / max(f, 1e-9) for s, f in v])), "rounds": rounds,
                     # The stage against its bytes at the memory's streaming rate of the same round.
                     "memory_floor_s": float(np.median([sum(nbytes[name]) / (g * 1e9) for g in stream_gbps])),
                     "memory_ratio": float(np.median([s * g * 1e9 / sum(nbytes[name]) for (s, _), g in zip(v, stream_gbps)]))}
              for name, v in times.items()}
    report["memory_gbps"] = float(np.median(stream_gbps))
    print(json.dumps(report))
    return 0


if __name__ == "__main__":
    sys.exit(main())
