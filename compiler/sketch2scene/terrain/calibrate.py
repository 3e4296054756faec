"""Depth calibration: affine depth (true = a * d + b, a > 0, b unknown) -> metric.

The scale a comes from the geometry itself. Along an image column, level ground
gives depth that falls by s * cot(e) per pixel down the image; a water surface is
exactly level. With enough water pixels we fit the level-surface relation there
(d = cot(e) / a * Y + c over the image-up offset Y); otherwise we take the median,
over all valid pixels, of the per-pixel depth step down each column. The step is a
monotonic function of the local slope toward the camera, so its median is the
level-ground value whenever the slopes of the terrain balance out.

The offset b is fixed by the scene convention that the image-center ray meets the
terrain at `camera.center_m`: depth 0 at the center (median of the valid pixels
nearest to it).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import fail
from ..geometry.camera import OrthoCamera

MIN_WATER_PIXELS = 400


@dataclass
class Calibration:
    scale: float  # a
    offset_m: float  # b
    method: str  # "metric", "water_plane" or "median_row_step"
    samples: int


def calibrate_depth(camera: OrthoCamera, depth: np.ndarray, valid: np.ndarray, water: np.ndarray | None,
                    kind: str) -> tuple[np.ndarray, Calibration]:
    """Metric depth (H, W) with NaN where invalid, and the calibration used."""
    if kind == "metric":
        return np.where(valid, depth, np.nan), Calibration(1.0, 0.0, "metric", int(valid.sum()))
    e = camera.elevation_rad
    cot_e = np.cos(e) / np.sin(e)
    water_px = valid & water if water is not None else np.zeros_like(valid)
    if water_px.sum() >= MIN_WATER_PIXELS:
        rows, cols = np.nonzero(water_px)
        _, y_off = camera.image_offsets_m(cols, rows)
        d = depth[rows, cols]
        # Robust line fit d = k * Y + c: least squares, then refit on the inliers.
        keep = np.ones(len(d), bool)
        for _ in range(3):
            k, c = np.polyfit(y_off[keep], d[keep], 1)
            resid = np.abs(d - (k * y_off + c))
            keep = resid <= max(3.0 * np.median(resid[keep]), 1e-9)
        scale, method, n = cot_e / k if k != 0 else -1.0, "water_plane", int(keep.sum())
    else:
        both = valid[1:, :] & valid[:-1, :]
        step = (depth[1:, :] - depth[:-1, :])[both]  # depth change one pixel down
        if step.size < 16:
            raise fail("S2S-E111", "too few valid pixel pairs to calibrate affine depth", actual=int(step.size))
        med = float(np.median(step))
        scale = -camera.pixel_size_m * cot_e / med if med != 0 else -1.0
        method, n = "median_row_step", int(step.size)
    if not np.isfinite(scale) or scale <= 0:
        raise fail("S2S-E111", "affine depth gives a non-positive scale: depth must grow away from the camera",
                   actual=float(scale), expected="> 0")
    metric = scale * depth
    offset = -_center_depth(metric, valid)
    return np.where(valid, metric + offset, np.nan), Calibration(float(scale), float(offset), method, n)


def _center_depth(depth: np.ndarray, valid: np.ndarray) -> float:
    h, w = depth.shape
    rows, cols = np.nonzero(valid)
    dist = np.hypot(rows + 0.5 - h / 2, cols + 0.5 - w / 2)
    nearest = np.argsort(dist, kind="stable")[:16]
    return float(np.median(depth[rows[nearest], cols[nearest]]))
