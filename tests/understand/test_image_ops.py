"""The classical parts of `understand`, against a synthetic scene's ground truth:
the page background, terrain labels, the inpainted basemap, RLE masks, NMS."""
import json

import numpy as np
from PIL import Image

from sketch2scene.defaults import UnderstandOptions
from sketch2scene.scene.loader import load_scene
from sketch2scene.scene.objects_loader import load_instances
from sketch2scene.understand.image_ops import background_mask, inpaint_basemap, nms, rle, terrain_labels


def _images(root):
    ref = np.asarray(Image.open(root / "image.png").convert("RGB"))
    base = np.asarray(Image.open(root / "basemap.png").convert("RGB"))
    return ref, base


def test_background_is_the_page_around_the_diorama(synth_scene):
    ref, _ = _images(synth_scene)
    scene = load_scene(synth_scene)
    page = background_mask(ref, UnderstandOptions())
    truth = ~np.isfinite(scene.depth)  # rays that hit nothing
    assert (page & truth).sum() / (page | truth).sum() > 0.95


def test_terrain_labels_from_colors_match_the_truth(synth_scene):
    _, base = _images(synth_scene)
    scene = load_scene(synth_scene)
    labels, classes = terrain_labels(base, background_mask(base, UnderstandOptions()), UnderstandOptions())
    valid = scene.labels != 255
    truth_names = np.array(scene.classes)[scene.labels[valid]]
    got_names = np.array(classes + ["none"])[np.minimum(labels[valid], len(classes))]
    accuracy = float((truth_names == got_names).mean())
    assert accuracy > 0.8, accuracy
    water_t, water_g = truth_names == "water", got_names == "water"
    assert (water_t & water_g).sum() / (water_t | water_g).sum() > 0.8


def test_inpainting_removes_objects(synth_scene):
    ref, base = _images(synth_scene)
    instances, _ = load_instances(synth_scene / "objects.json", synth_scene, ref.shape[:2])
    fg = np.zeros(ref.shape[:2], bool)
    for inst in instances:
        fg |= inst.mask
    filled = inpaint_basemap(ref, fg, UnderstandOptions())
    err_before = np.abs(ref[fg].astype(int) - base[fg]).mean()
    err_after = np.abs(filled[fg].astype(int) - base[fg]).mean()
    assert err_after < 0.6 * err_before, (err_after, err_before)
    far = ~np.asarray(__import__("scipy").ndimage.binary_dilation(fg, iterations=12))
    assert np.array_equal(filled[far], ref[far]), "pixels away from the objects are untouched"


def test_rle_round_trips_through_the_scene_loader(tmp_path):
    mask = np.zeros((37, 53), bool)
    mask[5:20, 8:30] = True
    mask[25, 40:50] = True
    (tmp_path / "objects.json").write_text(json.dumps({"instances": [
        {"id": "a", "category": "house", "score": 0.9, "segmentation": rle(mask)}]}))
    instances, problems = load_instances(tmp_path / "objects.json", tmp_path, mask.shape)
    assert not problems and np.array_equal(instances[0].mask, mask)


def test_nms_keeps_the_best_of_overlapping_boxes():
    boxes = np.array([[0, 0, 10, 10], [1, 1, 10, 10], [20, 20, 30, 30]], float)
    assert nms(boxes, np.array([0.5, 0.9, 0.3]), 0.6) == [1, 2]
