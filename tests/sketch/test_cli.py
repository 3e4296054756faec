"""`sketch2scene sketch` end to end: a valid, byte-identical bundle with previews and a
build report; the prompt's style reaches textures and species; nothing overwritten."""
import json
from pathlib import Path

import pytest

from sketch2scene.bundle.reader import read_bundle
from sketch2scene.cli import main
from sketch2scene.synth.sketches import save_sketch
from sketch2scene.bundle.validate import validate_bundle

PREVIEWS = ("heightmap", "splat", "placements", "render", "contact-sheet", "layout-fidelity")


def _files(root: Path) -> dict:
    return {p.relative_to(root).as_posix(): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


@pytest.fixture(scope="module")
def sketch_png(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("sketch") / "village.png"
    save_sketch(path, "river_village", 384, seed=1, rough=True)
    return path


def test_sketch_bundle_is_valid_deterministic_and_reported(sketch_png, tmp_path, capsys):
    args = ["sketch", str(sketch_png), "--seed", "4", "--render-px", "512"]
    assert main(args + ["-o", str(tmp_path / "a"), "--timings", str(tmp_path / "t.json")]) == 0
    out = capsys.readouterr().out
    assert "layout fidelity water" in out and "contact-sheet.png" in out
    assert main(args + ["-o", str(tmp_path / "b"), "--quiet"]) == 0
    assert capsys.readouterr().out == ""
    assert validate_bundle(tmp_path / "a") == []
    assert _files(tmp_path / "a") == _files(tmp_path / "b")
    report = json.loads((tmp_path / "a" / "build-report.json").read_text())
    sk = report["sketch"]
    assert sk["sha256"] and sk["view"] == "iso" and sk["seed"] == 4 and sk["style"] == "temperate"
    assert sk["style_source"] == "default" and "style temperate, from default" in out
    assert set(sk["layout_fidelity_iou"]) == {"water", "road", "building", "tree"}
    assert report["sketch"]["route"] == "direct" and report["scene"]["source"] == "world"
    assert report["counts"]["prefabs"] >= 6
    assert "layout" in json.loads((tmp_path / "t.json").read_text())
    bundle = read_bundle(tmp_path / "a")
    for name in PREVIEWS:
        assert f"previews/{name}.png" in bundle.blobs
    assert any(p.category == "bridge" for p in bundle.prefabs)


def test_other_seed_other_bundle(sketch_png, tmp_path):
    assert main(["sketch", str(sketch_png), "--render-px", "384", "-o", str(tmp_path / "a"), "--quiet"]) == 0
    assert main(["sketch", str(sketch_png), "--render-px", "384", "--seed", "9", "-o", str(tmp_path / "b"), "--quiet"]) == 0
    assert (tmp_path / "a" / "terrain" / "heightmap.r16").read_bytes() != (tmp_path / "b" / "terrain" / "heightmap.r16").read_bytes()


def test_snowy_prompt_gives_snow_and_conifers(sketch_png, tmp_path):
    assert main(["sketch", str(sketch_png), "--render-px", "384", "--prompt", "a snowy village in winter",
                 "-o", str(tmp_path / "a"), "--quiet"]) == 0
    bundle = read_bundle(tmp_path / "a")
    assert "snow" in {layer.category for layer in bundle.terrain.layers}
    assert {p.id for p in bundle.tree_prototypes} == {"conifer"}
    assert bundle.report["sketch"]["style"] == "snowy"


def test_style_option_wins_over_the_prompt_and_is_listed(sketch_png, tmp_path, capsys):
    assert main(["sketch", str(sketch_png), "--render-px", "384", "--style", "coast", "--prompt", "a snowy village",
                 "--relief", "gentle", "-o", str(tmp_path / "a")]) == 0
    assert "style coast, from --style" in capsys.readouterr().out
    bundle = read_bundle(tmp_path / "a")
    assert bundle.report["sketch"]["style"] == "coast" and bundle.report["sketch"]["style_source"] == "--style"
    assert {p.id for p in bundle.tree_prototypes} <= {"palm"} and "sand" in {layer.category for layer in bundle.terrain.layers}
    assert main(["styles"]) == 0
    listed = capsys.readouterr().out.splitlines()
    with pytest.raises(SystemExit) as done:
        main(["sketch", "--style", "list"])
    assert done.value.code == 0 and capsys.readouterr().out.splitlines() == listed
    assert [line.split()[0] for line in listed] == ["snowy", "alpine", "coast", "desert", "temperate"]


@pytest.mark.parametrize("flag, value, code", [("--style", "beach", "S2S-E180"), ("--style", "lunar", "S2S-E180"),
                                               ("--relief", "steep", "S2S-E181"), ("--relief", "9", "S2S-E181"),
                                               ("--relief", "nan", "S2S-E181")])
def test_unknown_style_or_relief_is_a_usage_error_with_its_code(sketch_png, tmp_path, capsys, flag, value, code):
    with pytest.raises(SystemExit) as done:
        main(["sketch", str(sketch_png), flag, value, "-o", str(tmp_path / "a")])
    err = capsys.readouterr().err
    assert done.value.code == 2 and err.startswith(code) and not (tmp_path / "a").exists()
    if code == "S2S-E180":
        assert "snowy, alpine, coast, desert, temperate" in err


def test_keep_scene_writes_a_compilable_scene_and_never_overwrites(sketch_png, tmp_path, capsys):
    scene = tmp_path / "scene"
    assert main(["sketch", str(sketch_png), "--render-px", "384", "--keep-scene", str(scene), "-o", str(tmp_path / "a"),
                 "--quiet"]) == 0
    assert (scene / "scene.json").is_file()
    assert main(["compile", str(scene), "-o", str(tmp_path / "c"), "--quiet"]) == 0
    before = _files(scene)
    assert main(["sketch", str(sketch_png), "--keep-scene", str(scene), "-o", str(tmp_path / "d"), "--quiet"]) == 1
    assert "S2S-E902" in capsys.readouterr().err
    assert _files(scene) == before and not (tmp_path / "d").exists()


def test_existing_good_bundle_survives_a_failed_build(sketch_png, tmp_path):
    out = tmp_path / "a"
    assert main(["sketch", str(sketch_png), "--render-px", "384", "-o", str(out), "--quiet"]) == 0
    before = _files(out)
    (tmp_path / "bad.png").write_bytes(b"garbage")
    assert main(["sketch", str(tmp_path / "bad.png"), "-o", str(out), "--quiet"]) == 1
    assert _files(out) == before


@pytest.mark.parametrize("flag, value", [("--elevation", "95"), ("--size-m", "1"), ("--render-px", "20")])
def test_usage_errors(sketch_png, tmp_path, capsys, flag, value):
    with pytest.raises(SystemExit) as exc:
        main(["sketch", str(sketch_png), "-o", str(tmp_path / "a"), flag, value])
    assert exc.value.code == 2 and "S2S-E901" in capsys.readouterr().err
    assert not (tmp_path / "a").exists()


def test_output_that_is_not_a_bundle_is_refused_before_building(sketch_png, tmp_path, capsys):
    out = tmp_path / "notes"
    out.mkdir()
    (out / "mine.txt").write_text("keep")
    assert main(["sketch", str(sketch_png), "-o", str(out), "--quiet"]) == 1
    err = capsys.readouterr().err
    assert "S2S-E902" in err and "done" not in err, "refused before any stage ran"
    assert (out / "mine.txt").read_text() == "keep"
