"""How much of a noisy monocular depth's warp could any calibration take off? A ceiling
for the noisy affine cases of the rugged sweep (a bench, not the product: the truth
is put in by hand):

    .venv/bin/python bench/warp_ceiling.py --scenes DIR [--seeds 101 102] [--elevations 30]
        [--markdown FILE]

The warp is the stored depth through the truth's affine map minus the true metric
depth (ground_truth/depth_m.npy), per terrain pixel, median-filtered over 5 x 5
pixels so the per-pixel noise drops out. Scene format v1 shows it only where the
ground's shape is known: level water, the tile's boundary pixels (its near and far
edges, 3 pixels deep) and its side walls. An oracle is given the true warp on every
one of those pixels, interpolates it (Gaussian normalized convolution; the best of
several widths for each case, chosen with the truth) and takes it off. Reported on
land, in meters along the view, each after the best affine map of the depth that
remains (an ideal scale and offset, fitted with the truth):

- "none": no warp taken off (an ideal affine calibration alone);
- "oracle": the oracle's interpolated warp taken off first.

The position target is a median over buildings; so is the last column's second
figure, over every land pixel.

A depth error along the view moves a point by that much times cos(elevation) over
the ground, so the last column is what the oracle would leave of an object's
position error. The objects' own depth is not in scene format v1 (the depth is the
basemap's, objects inpainted away), so their roofs and walls cannot add a cue.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np


SIGMAS_PX = (16.0, 32.0, 64.0, 128.0)


def _affine_residual(w: np.ndarray, d: np.ndarray) -> np.ndarray:
    """w minus its least-squares fit a * d + b (what an ideal scale and offset absorb)."""
    design = np.stack([d, np.ones_like(d)], axis=1)
    sol = np.linalg.lstsq(design, w, rcond=None)[0]
    return w - design @ sol


def run_case(case: dict, scenes: Path) -> dict:
    import cv2
    from scipy import ndimage

    from rugged_objects import case_scene

    from sketch2scene.scene.loader import load_scene

    name, root = case_scene(case, scenes)
    scene = load_scene(root)
    model = json.loads((root / "ground_truth" / "truth.json").read_text())["depth_model"]
    true_m = np.load(root / "ground_truth" / "depth_m.npy").astype(np.float64)
    stored = scene.depth
    every = np.isfinite(stored) & np.isfinite(true_m)  # terrain and the tile's side walls
    warp = np.where(every, model["a"] * stored + model["b"] - true_m, 0.0)
    warp = np.where(every, ndimage.median_filter(warp, size=5), 0.0)
    water = np.zeros_like(every)
    if "water" in scene.classes:
        water = (scene.labels == scene.classes.index("water")) & scene.valid
    terrain = scene.valid
    border = terrain & ~ndimage.binary_erosion(terrain, iterations=3, border_value=0)
    walls = every & ~terrain
    seen = water | border | walls
    land = terrain & ~water & ~border
    d = true_m[land]

    def rms(v: np.ndarray) -> float:
        return float(np.sqrt(np.mean(v ** 2)))

    left = _affine_residual(warp[land], d)
    none = best = rms(left)
    for sigma in SIGMAS_PX:
        num = cv2.GaussianBlur(np.where(seen, warp, 0.0), (0, 0), sigma)
        den = cv2.GaussianBlur(seen.astype(np.float64), (0, 0), sigma)
        # Where few seen pixels lie under the kernel the estimate shrinks to no warp.
        est = num / (den + 0.05)
        r = _affine_residual(warp[land] - est[land], d)
        if rms(r) < best:
            best, left = rms(r), r
    cos_e = float(np.cos(np.radians(case["elevation_deg"])))
    return {"case": name, "seen_share": float(seen.sum() / every.sum()), "warp_rms_m": rms(warp[land]),
            "none_m": none, "oracle_m": best, "oracle_ground_m": best * cos_e,
            "oracle_ground_median_m": float(np.median(np.abs(left))) * cos_e}


def markdown(rows: list[dict]) -> str:
    lines = ["| case | pixels that show the warp | warp RMS on land m | after an ideal scale and offset m "
             "| oracle from water, edges and walls m | its error over the ground: RMS, median m |",
             "|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['case']} | {r['seen_share']:.1%} | {r['warp_rms_m']:.2f} | {r['none_m']:.2f} | "
                     f"{r['oracle_m']:.2f} | {r['oracle_ground_m']:.2f}, {r['oracle_ground_median_m']:.2f} |")
    median = [r["oracle_ground_median_m"] for r in rows]
    lines += ["", f"Over the ground, the median error the oracle leaves: {np.median(median):.2f} m at the median case, "
                  f"{np.min(median):.2f} m at the least; {sum(m <= 1.0 for m in median)} of {len(rows)} cases within 1 m."]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    from rugged_objects import add_case_filters, report, run_selected

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_case_filters(ap, ["noisy_affine"])
    ap.add_argument("--scenes", type=Path, default=None, help="folder for the rendered scenes (kept; default a temporary one)")
    ap.add_argument("--markdown", type=Path, default=None, help="write the table here too")
    args = ap.parse_args(argv)
    if any(k != "noisy_affine" for k in args.kinds):
        raise SystemExit("the warp ceiling is measured on noisy_affine depth only (its warp is in meters of depth)")
    report(markdown(run_selected(args, run_case)), args.markdown)
    return 0


if __name__ == "__main__":
    sys.exit(main())
