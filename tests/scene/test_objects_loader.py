"""objects.json decoding: RLE (list and compressed), polygons and PNG masks agree;
bad instances are reported by id."""
import json

import numpy as np
import pycocotools.mask as cocomask
import pytest
from PIL import Image

from sketch2scene.cli import main
from sketch2scene.scene.objects_loader import load_instances

H, W = 40, 50


def _mask():
    m = np.zeros((H, W), bool)
    m[10:25, 5:30] = True
    return m


def _rle_list(m):
    flat = m.T.reshape(-1)
    change = np.flatnonzero(flat[1:] != flat[:-1]) + 1
    runs = np.diff(np.concatenate([[0], change, [flat.size]])).tolist()
    return [0] + runs if flat[0] else runs


def _write(tmp_path, instances):
    (tmp_path / "objects.json").write_text(json.dumps({"instances": instances}))
    return load_instances(tmp_path / "objects.json", tmp_path, (H, W))


def test_encodings_agree(tmp_path):
    m = _mask()
    compressed = cocomask.encode(np.asfortranarray(m.astype(np.uint8)))["counts"].decode()
    (tmp_path / "masks").mkdir()
    Image.fromarray(m.astype(np.uint8) * 255).save(tmp_path / "masks/3.png")
    inst, problems = _write(tmp_path, [
        {"id": 1, "category": "house", "segmentation": {"size": [H, W], "counts": _rle_list(m)}},
        {"id": 2, "category": "house", "segmentation": {"size": [H, W], "counts": compressed}},
        {"id": 3, "category": "house", "segmentation": {"png": "masks/3.png"}},
        {"id": 4, "category": "house", "segmentation": [[5, 10, 30, 10, 30, 25, 5, 25]]},
    ])
    assert problems == []
    for i in inst[:3]:
        assert np.array_equal(i.mask, m), i.id
    # A polygon covers the same area up to its boundary pixels.
    assert (inst[3].mask & m).sum() / (inst[3].mask | m).sum() > 0.9


@pytest.mark.parametrize("seg, why", [
    ({"size": [H, W], "counts": [H * W]}, "empty"),
    ({"size": [10, 10], "counts": [100]}, "size"),
    ({"size": [H, W], "counts": [5, 10]}, "sum"),
    ({"size": [H, W], "counts": [-5, H * W + 5]}, "non-negative"),
    ({"size": [H, W], "counts": [2**40]}, "non-negative"),
    ([[1, 2, "3", 4, 5, 6]], "finite"),
    ({"svg": "<path/>"}, "unknown"),
    ({"png": "../../etc/passwd"}, "leaves"),
])
def test_bad_instances_are_reported_by_id(tmp_path, seg, why):
    doc = [{"id": "bad7", "category": "house", "segmentation": seg},
           {"id": "ok", "category": "house", "segmentation": {"size": [H, W], "counts": _rle_list(_mask())}}]
    (tmp_path / "objects.json").write_text(json.dumps({"instances": doc}, allow_nan=True))
    inst, problems = load_instances(tmp_path / "objects.json", tmp_path, (H, W))
    assert [i.id for i in inst] == ["ok"]
    assert len(problems) == 1 and "bad7" in problems[0].message and problems[0].code == "S2S-E113"
    assert why in problems[0].message


def test_nan_is_not_json(tmp_path):
    from sketch2scene.errors import S2SError

    (tmp_path / "objects.json").write_text('{"instances": [{"id": 1, "category": "house", "segmentation": [[1, 2, NaN, 4, 5, 6]]}]}')
    with pytest.raises(S2SError) as err:
        load_instances(tmp_path / "objects.json", tmp_path, (H, W))
    assert err.value.problems[0].code == "S2S-E051"


def test_strict_fails_default_skips_with_warning(small_scene, tmp_path, capsys):
    from tests.conftest import copy_scene

    scene = copy_scene(small_scene, tmp_path / "scene")
    doc = json.loads((scene / "objects.json").read_text())
    doc["instances"].append({"id": "broken", "category": "house", "segmentation": {"size": [1, 1], "counts": [1]}})
    (scene / "objects.json").write_text(json.dumps(doc))
    assert main(["compile", str(scene), "-o", str(tmp_path / "strict"), "--strict"]) == 1
    assert "S2S-E113" in capsys.readouterr().err and not (tmp_path / "strict").exists()
    assert main(["compile", str(scene), "-o", str(tmp_path / "lenient")]) == 0
    report = json.loads((tmp_path / "lenient" / "build-report.json").read_text())
    assert any(w["code"] == "S2S-W103" and "broken" in w["message"] for w in report["warnings"])


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_rle_crops_are_the_tight_box_of_the_full_mask(tmp_path, seed):
    """The crop and origin read from the RLE's runs equal those of the full decoded
    mask, for scattered masks that touch the image's edges and corners."""
    from sketch2scene.scene.objects_loader import Instance

    rng = np.random.default_rng(seed)
    m = np.zeros((H, W), bool)
    for _ in range(4):
        r, c = rng.integers(0, H), rng.integers(0, W)
        m[max(r - 3, 0) : r + 4, max(c - 5, 0) : c + 2] = True
    m[rng.integers(0, H), 0] = m[H - 1, rng.integers(0, W)] = True
    compressed = cocomask.encode(np.asfortranarray(m.astype(np.uint8)))["counts"].decode()
    inst, problems = _write(tmp_path, [
        {"id": 1, "category": "house", "segmentation": {"size": [H, W], "counts": _rle_list(m)}},
        {"id": 2, "category": "house", "segmentation": {"size": [H, W], "counts": compressed}},
    ])
    want = Instance.from_mask("w", "house", m, 1.0, None)
    assert problems == []
    for i in inst:
        assert i.origin == want.origin and np.array_equal(i.crop, want.crop), i.id
