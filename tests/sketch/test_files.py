"""Sketch files: the one-hot form round-trips, and bad files fail with their code,
naming the file, before anything is written."""
import json

import numpy as np
import pytest
from PIL import Image

from sketch2scene.cli import main
from sketch2scene.errors import S2SError
from sketch2scene.sketch.files import load_sketch
from sketch2scene.synth.sketches import save_sketch


def test_onehot_round_trip(tmp_path):
    save_sketch(tmp_path / "s.png", "lake_town", 256, seed=2, rough=True)
    assert main(["sketch-encode", str(tmp_path / "s.png"), "-o", str(tmp_path / "oh.npy")]) == 0
    side = json.loads((tmp_path / "oh.json").read_text())
    onehot = np.load(tmp_path / "oh.npy")
    png = load_sketch(tmp_path / "s.png")
    assert side["categories"] == png.categories and onehot.dtype == np.uint8
    assert onehot.shape == (len(png.categories), 256, 256)
    again = load_sketch(tmp_path / "oh.npy")
    assert again.categories == png.categories and np.array_equal(again.masks, png.masks)


def test_onehot_channels_may_overlap(tmp_path):
    arr = np.zeros((2, 32, 32), np.float32)
    arr[0, :, 10:20] = 1
    arr[1, 12:18, :] = 1  # a road across the river
    np.save(tmp_path / "x.npy", arr)
    (tmp_path / "x.json").write_text(json.dumps({"categories": ["water", "road"]}))
    s = load_sketch(tmp_path / "x.npy")
    assert (s.mask("water") & s.mask("road")).sum() == 60


@pytest.mark.parametrize("case", ["count", "missing_json", "unknown", "ndim", "nan"])
def test_bad_onehot(tmp_path, case):
    arr = np.zeros((2, 32, 32), np.float32)
    cats = ["water", "road"]
    if case == "count":
        cats = ["water", "road", "tree"]
    if case == "unknown":
        cats = ["water", "lava"]
    if case == "ndim":
        arr = arr[0]
    if case == "nan":
        arr[0, 0, 0] = np.nan
    np.save(tmp_path / "x.npy", arr)
    if case != "missing_json":
        (tmp_path / "x.json").write_text(json.dumps({"categories": cats}))
    with pytest.raises(S2SError) as exc:
        load_sketch(tmp_path / "x.npy")
    p = exc.value.problems[0]
    assert p.code == "S2S-E122" and p.file.endswith((".npy", ".json")), p.format()


@pytest.mark.parametrize("content", [b"", b"not a png", b"\x89PNG\r\n\x1a\n" + b"\0" * 20])
def test_unreadable_sketch_fails_and_writes_nothing(tmp_path, capsys, content):
    (tmp_path / "s.png").write_bytes(content)
    out = tmp_path / "bundle"
    assert main(["sketch", str(tmp_path / "s.png"), "-o", str(out), "--quiet"]) == 1
    err = capsys.readouterr().err
    assert "S2S-E120" in err and "s.png" in err
    assert not out.exists()


def test_tiny_sketch_is_refused(tmp_path):
    Image.new("RGB", (8, 8), "white").save(tmp_path / "s.png")
    with pytest.raises(S2SError) as exc:
        load_sketch(tmp_path / "s.png")
    assert exc.value.problems[0].code == "S2S-E120" and exc.value.problems[0].actual == [8, 8]
