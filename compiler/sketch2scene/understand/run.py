"""Image -> scene: the paper's "Visual Scene Understanding" front with local models.
depth (the model's monocular disparity, calibrated by the compiler), instances (open-vocabulary boxes ->
SAM masks), terrain labels (basemap colors), the empty basemap (inpainting)."""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ..defaults import UnderstandOptions
from ..errors import Problem
from .image_ops import background_mask, inpaint_basemap, nms, rle, terrain_labels


@dataclass
class UnderstoodScene:
    """What understand_image made of a concept image: scene.json's document and the
    arrays of its files (reference, basemap, depth, labels, instances)."""

    scene_doc: dict
    reference: np.ndarray  # uint8 (H, W, 3)
    basemap: np.ndarray  # uint8 (H, W, 3)
    depth: np.ndarray  # float32 (H, W), disparity (larger = nearer), NaN = no terrain
    labels: np.ndarray  # uint8 (H, W)
    classes: list[str]
    instances: list[dict]
    warnings: list[Problem] = field(default_factory=list)
    timings_s: dict[str, float] = field(default_factory=dict)


def understand_image(rgb: np.ndarray, opts: UnderstandOptions, depth_model, detector=None, segmenter=None,
                     inpainter=None, on_stage=None) -> UnderstoodScene:
    """Everything a scene folder holds, from one isometric image.

    Parameters
    ----------
    rgb : (H, W, 3) uint8
        The image, sRGB.
    opts : UnderstandOptions
    depth_model : DepthModel
        predict(rgb) -> disparity float32 (H, W).
    detector : Detector, optional
        With segmenter, finds the objects; without them the scene has terrain only
        (S2S-W130).
    segmenter : Segmenter, optional
    inpainter : Inpainter, optional
        Paints the basemap under the objects; None: OpenCV's inpainting.
    on_stage : callable, optional
        Called with each stage's name as it starts.

    Returns
    -------
    UnderstoodScene
        reference and basemap uint8 (H, W, 3), depth float32 (H, W) disparity (NaN =
        no terrain), labels uint8 (H, W), the instances and the scene document.
    """
    stage = on_stage or (lambda name: None)
    timings: dict[str, float] = {}
    warnings: list[Problem] = []
    h, w = rgb.shape[:2]
    page = background_mask(rgb, opts)

    stage("objects")
    t0 = time.perf_counter()
    instances: list[dict] = []
    owner = np.full((h, w), -1, np.int32)  # pixel -> instance, best score first
    if detector is not None and segmenter is not None:
        dets = detector.detect(rgb, list(opts.categories), opts.detector_threshold)
        if dets:
            boxes = np.array([d.box_xyxy for d in dets])
            keep = nms(boxes, np.array([d.score for d in dets]), opts.nms_iou)
            dets = [dets[k] for k in keep]
            masks = segmenter.masks(rgb, [d.box_xyxy for d in dets])
            for k, (det, mask) in enumerate(zip(dets, masks)):
                mask = mask & (owner < 0) & ~page
                if mask.sum() < opts.min_instance_px:
                    continue
                owner[mask] = k
                ys, xs = np.nonzero(mask)
                instances.append({"id": f"det{k}", "category": det.category, "score": round(det.score, 4),
                                  "bbox": [int(xs.min()), int(ys.min()), int(np.ptp(xs) + 1), int(np.ptp(ys) + 1)],
                                  "segmentation": rle(mask)})
    else:
        warnings.append(Problem("S2S-W130", "no --detector and --segmenter: the scene has terrain only"))
    timings["objects"] = time.perf_counter() - t0

    stage("basemap")
    t0 = time.perf_counter()
    foreground = owner >= 0
    if inpainter is not None and foreground.any():
        from scipy import ndimage

        grown = ndimage.binary_dilation(foreground, iterations=opts.inpaint_dilate_px) & ~page
        basemap = inpainter.inpaint(rgb, grown, opts.inpaint_prompt)
    else:
        basemap = inpaint_basemap(rgb, foreground, opts)
    timings["basemap"] = time.perf_counter() - t0

    stage("labels")
    t0 = time.perf_counter()
    labels, classes = terrain_labels(basemap, page, opts)
    timings["labels"] = time.perf_counter() - t0

    stage("depth")
    t0 = time.perf_counter()
    disparity = depth_model.predict(basemap)  # depth of the ground, objects removed
    # The compiler calibrates disparity itself (terrain.calibrate): scale and shift.
    depth = np.where(page, np.nan, disparity).astype(np.float32)
    timings["depth"] = time.perf_counter() - t0

    doc = {
        "format": "sketch2scene.scene/1",
        "camera": {"projection": "orthographic", "azimuth_deg": opts.azimuth_deg, "elevation_deg": opts.elevation_deg,
                   "pixel_size_m": opts.pixel_size_m, "center_m": [0.0, 0.0, 0.0]},
        "images": {"reference": "image.png", "basemap": "basemap.png"},
        "depth": {"path": "depth.npy", "kind": "disparity"},
        "terrain_labels": {"path": "terrain_labels.png", "classes": classes},
        "objects": {"path": "objects.json"},
        "understand": {"depth": "the depth model's disparity (inverse depth up to scale and shift)",
                       "basemap": "diffusers inpainting" if inpainter is not None else "OpenCV Telea inpainting",
                       "categories": list(opts.categories), "instances": len(instances)},
    }
    return UnderstoodScene(doc, rgb, basemap, depth, labels, classes, instances, warnings, timings)
