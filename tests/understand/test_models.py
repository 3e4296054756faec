"""The real loading and inference code on tiny models: shapes, dtypes, devices,
and clear errors for missing files, extras and devices."""
import sys

import numpy as np
import pytest

from sketch2scene.errors import S2SError
from sketch2scene.understand.models import DepthModel, Detector, Inpainter, Segmenter, check_model_folder, pick_device


def _rgb(h=150, w=220, seed=0):
    return np.random.default_rng(seed).integers(0, 256, (h, w, 3), dtype=np.uint8)


def test_depth_model_gives_one_float_per_pixel(tiny_models):
    model = DepthModel(tiny_models["depth"], "cpu")
    out = model.predict(_rgb())
    assert out.shape == (150, 220) and out.dtype == np.float32 and np.isfinite(out).all()
    assert next(model.model.parameters()).device.type == "cpu"


def test_detector_boxes_lie_in_the_image_and_name_a_query(tiny_models):
    dets = Detector(tiny_models["detector"], "cpu").detect(_rgb(), ["building", "tree"], threshold=0.0)
    assert dets
    for d in dets:
        x0, y0, x1, y1 = d.box_xyxy
        assert 0 <= x0 < x1 <= 220 and 0 <= y0 < y1 <= 150 and d.category in ("building", "tree") and 0 <= d.score <= 1


def test_segmenter_gives_one_full_size_mask_per_box(tiny_models):
    masks = Segmenter(tiny_models["segmenter"], "cpu").masks(_rgb(), [(10, 10, 80, 60), (100, 20, 200, 140)])
    assert masks.shape == (2, 150, 220) and masks.dtype == bool
    assert Segmenter(tiny_models["segmenter"], "cpu").masks(_rgb(), []).shape == (0, 150, 220)


def test_missing_model_files_are_named(tmp_path):
    (tmp_path / "m").mkdir()
    (tmp_path / "m" / "config.json").write_text("{}")
    with pytest.raises(S2SError) as exc:
        check_model_folder(tmp_path / "m", "depth model", "--depth-model")
    p = exc.value.problems[0]
    assert p.code == "S2S-E131" and "model.safetensors" in p.message and "preprocessor_config.json" in p.message


def test_cuda_without_a_gpu_is_a_usage_error():
    import torch

    if torch.cuda.is_available():
        assert pick_device("cuda") == "cuda"
    else:
        with pytest.raises(S2SError) as exc:
            pick_device("cuda")
        assert exc.value.problems[0].code == "S2S-E901"


def test_missing_extra_is_explained(tiny_models, monkeypatch):
    monkeypatch.setitem(sys.modules, "transformers", None)  # import fails as if not installed
    with pytest.raises(S2SError) as exc:
        DepthModel(tiny_models["depth"], "cpu")
    p = exc.value.problems[0]
    assert p.code == "S2S-E130" and "[understand]" in p.message


def test_inpainter_repaints_only_the_mask_and_is_seeded(tiny_models):
    rgb = _rgb(100, 140)
    mask = np.zeros((100, 140), bool)
    mask[30:60, 40:90] = True
    a = Inpainter(tiny_models["inpainter"], "cpu", steps=2, seed=1).inpaint(rgb, mask, "empty terrain")
    b = Inpainter(tiny_models["inpainter"], "cpu", steps=2, seed=1).inpaint(rgb, mask, "empty terrain")
    assert a.shape == rgb.shape and a.dtype == np.uint8
    assert np.array_equal(a[~mask], rgb[~mask]) and not np.array_equal(a[mask], rgb[mask])
    assert np.array_equal(a, b), "same seed, same basemap"


def test_inpainter_folder_must_be_a_pipeline(tmp_path):
    with pytest.raises(S2SError) as exc:
        Inpainter(tmp_path, "cpu")
    assert exc.value.problems[0].code == "S2S-E131" and "model_index.json" in exc.value.problems[0].message
