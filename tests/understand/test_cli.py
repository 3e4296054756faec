"""`sketch2scene understand` end to end on a synthetic concept image: the scene
folder it writes loads, compiles and validates; bad calls fail with their code and
write nothing."""
import json

import numpy as np
import pytest

from sketch2scene.cli import main
from sketch2scene.scene.loader import load_scene
from sketch2scene.bundle.validate import validate_bundle


def test_understand_with_all_models_writes_a_valid_scene(synth_scene, tiny_models, tmp_path, capsys):
    out = tmp_path / "scene"
    assert main(["understand", str(synth_scene / "image.png"), "-o", str(out), "--pixel-size", "0.55",
                 "--depth-model", str(tiny_models["depth"]), "--detector", str(tiny_models["detector"]),
                 "--segmenter", str(tiny_models["segmenter"]), "--inpainter", str(tiny_models["inpainter"]),
                 "--inpaint-steps", "2"]) == 0
    assert "next: sketch2scene compile" in capsys.readouterr().out
    scene = load_scene(out)
    doc = json.loads((out / "scene.json").read_text())
    assert doc["depth"]["kind"] == "disparity"
    assert doc["understand"]["basemap"] == "diffusers inpainting"
    assert scene.instances, "the random detector finds a few boxes over the threshold"
    assert scene.depth.shape == scene.basemap.shape[:2]
    assert all(inst.category in ("building", "house", "tree", "bridge", "rock", "boat") for inst in scene.instances)


def test_terrain_only_scene_compiles_and_validates(synth_scene, tiny_models, tmp_path, capsys):
    """The random detector and SAM cover random parts of the image, which then get
    inpainted; the depth model (fitted to this scene) gives a depth the compiler can
    calibrate only on the image it was fitted to, so the compile runs without them."""
    out = tmp_path / "scene"
    assert main(["understand", str(synth_scene / "image.png"), "-o", str(out), "--pixel-size", "0.55",
                 "--depth-model", str(tiny_models["depth"]), "--quiet"]) == 0
    assert "S2S-W130" in capsys.readouterr().err
    assert json.loads((out / "objects.json").read_text()) == {"instances": []}
    # A tiny random model's disparity has no straight tile edges or level water: the
    # calibration refuses it, naming the fix, and the scale and shift given in
    # scene.json as the message says make it compile.
    assert main(["compile", str(out), "-o", str(tmp_path / "bundle"), "--quiet"]) == 1
    assert "S2S-E116" in capsys.readouterr().err
    assert not (tmp_path / "bundle").exists()
    doc = json.loads((out / "scene.json").read_text())
    disparity = np.load(out / doc["depth"]["path"])
    doc["depth"].update(scale=50.0, shift=float(np.nanmin(disparity)) - 1.0)
    (out / "scene.json").write_text(json.dumps(doc))
    assert main(["compile", str(out), "-o", str(tmp_path / "bundle"), "--quiet"]) == 0
    assert validate_bundle(tmp_path / "bundle") == []


def test_no_depth_model_is_a_usage_error_naming_the_option(synth_scene, tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["understand", str(synth_scene / "image.png"), "-o", str(tmp_path / "s")])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "S2S-E901" in err and "--depth-model" in err
    assert not (tmp_path / "s").exists()


def test_help_marks_the_depth_model_required(capsys):
    with pytest.raises(SystemExit):
        main(["understand", "--help"])
    out = capsys.readouterr().out
    usage = out[:out.index("\n\n")]
    assert "--depth-model FOLDER" in usage and "[--depth-model" not in usage
    assert "required" in out and "preprocessor_config.json" in out


def test_a_missing_model_folder_says_so(synth_scene, tmp_path, capsys):
    assert main(["understand", str(synth_scene / "image.png"), "-o", str(tmp_path / "s"),
                 "--depth-model", str(tmp_path / "nowhere")]) == 1
    err = capsys.readouterr().err
    assert "S2S-E131" in err and "no depth model folder here" in err and "nowhere" in err
    assert "lacks" not in err and not (tmp_path / "s").exists()


def test_existing_folder_is_never_overwritten(synth_scene, tiny_models, tmp_path, capsys):
    out = tmp_path / "scene"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    assert main(["understand", str(synth_scene / "image.png"), "-o", str(out), "--depth-model",
                 str(tiny_models["depth"])]) == 1
    assert "S2S-E902" in capsys.readouterr().err and (out / "keep.txt").read_text() == "mine"


def test_unreadable_image(tmp_path, capsys):
    (tmp_path / "x.png").write_bytes(b"nope")
    assert main(["understand", str(tmp_path / "x.png"), "-o", str(tmp_path / "s"), "--depth-model", str(tmp_path)]) == 1
    assert "S2S-E132" in capsys.readouterr().err


def test_detector_needs_a_segmenter(synth_scene, tmp_path, capsys):
    assert main(["understand", str(synth_scene / "image.png"), "-o", str(tmp_path / "s"), "--depth-model", "m",
                 "--detector", "d"]) == 2
    assert "S2S-E901" in capsys.readouterr().err
