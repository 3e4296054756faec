"""A world from a folder of scene folders: four scenes rendered from one synthetic
world (synth.render.synthesize_tiled), each placed by its own camera, compiled on
the 2-worker cluster; seams read from the RAW files, placement and heights against
the generator's truth of each part, and grids that are not grids."""
from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from sketch2scene.bundle.validate import validate_bundle
from sketch2scene.cli import main
from sketch2scene.defaults import CompileOptions
from sketch2scene.errors import S2SError
from sketch2scene.synth.render import synthesize_tiled
from sketch2scene.synth.world import SynthOptions
from sketch2scene.tiles.commands import compile_scenes_tiled
from sketch2scene.tiles.scenes import is_scene_world, plan_scene_world

from .test_build import _assert_seams, _raw_tiles

PART_M = 80.0
R = 65


@pytest.fixture(scope="module")
def scenes(tmp_path_factory) -> tuple[Path, dict]:
    root = tmp_path_factory.mktemp("scene-world") / "scenes"
    opts = SynthOptions(size_px=256, terrain_size_m=2 * PART_M, relief_m=20.0, grid_resolution=257, n_buildings=6,
                        n_trees=20, seed=5)
    _, names = synthesize_tiled(root, opts, 2)
    return root, names


def _args(**kw) -> argparse.Namespace:
    base = dict(tiles=None, tile_resolution=R, workers=None, scheduler=None, resume=False, quiet=True, timings=None,
                heightmap_format=None, watch=False)
    return argparse.Namespace(**{**base, **kw})


@pytest.fixture(scope="module")
def world(scenes, two_workers, tmp_path_factory) -> Path:
    root, _ = scenes
    out = tmp_path_factory.mktemp("scene-world-out") / "world"
    assert is_scene_world(root)
    assert compile_scenes_tiled(_args(scene=str(root), output=str(out)), CompileOptions(), cluster=two_workers) == 0
    return out


def test_world_of_scene_folders_validates_and_its_seams_are_bit_equal(world):
    assert [p for p in validate_bundle(world) if p.is_error] == []
    _assert_seams(world)  # every shared edge, from the RAW files
    tiles, count = _raw_tiles(world)
    assert count == [2, 2] and tiles[(0, 0)].shape == (R, R)
    report = json.loads((world / "build-report.json").read_text())
    assert report["world"]["seams"]["max_height_code_difference"] == 0
    assert not [w for w in report["world"]["seam_warnings"] if w["code"] == "S2S-W070"]  # splat continuous
    assert not [p for p in ("passes", ".s2s-scenes", ".s2s-inputs") if (world / p).exists()]  # the build's own files


def test_each_scene_lands_on_its_own_part_of_the_world(scenes, world):
    """The tile a scene was compiled to is where its part of the world lies (the
    generator's truth per part: extent and heights), whatever the folder names."""
    root, names = scenes
    m = json.loads((world / "manifest.json").read_text())
    grid = m["terrain"]["tile_grid"]
    base_y, size_y = m["terrain"]["position"][1], m["terrain"]["size"][1]
    tiles, _ = _raw_tiles(world)
    for name, ix in names.items():
        truth = json.loads((root / name / "ground_truth" / "truth.json").read_text())
        x0, z0, side = truth["extent_m"]
        entry = next(e for e in m["terrain"]["tiles"] if tuple(e["index"]) == ix)
        assert entry["position"][0] == pytest.approx(x0, abs=1e-6) and entry["position"][2] == pytest.approx(z0, abs=1e-6)
        assert grid["tile_size"] == pytest.approx([side, side])
        want = np.load(root / name / "ground_truth" / "heightmap.npy")  # (2 (R - 1) + 1)^2 over the same part
        step = (want.shape[0] - 1) // (R - 1)
        got = base_y + tiles[ix].astype(np.float64) / 65535.0 * size_y
        err = got - want[::step, ::step]
        assert np.sqrt(np.mean(err ** 2)) < 0.6, name  # 0.07-0.30 m measured, on 20 m of relief


def _scene_jsons(root: Path, dst: Path) -> Path:
    """The scene.json files alone (the grid is planned from them)."""
    for scene in sorted(p for p in root.iterdir() if p.is_dir()):
        (dst / scene.name).mkdir(parents=True)
        shutil.copy(scene / "scene.json", dst / scene.name / "scene.json")
    return dst


def _edit(path: Path, fn) -> None:
    doc = json.loads(path.read_text())
    fn(doc)
    path.write_text(json.dumps(doc))


def test_scene_folders_that_do_not_tile_a_grid_are_refused(scenes, tmp_path, capsys):
    root, names = scenes
    moved = _scene_jsons(root, tmp_path / "moved")
    first = sorted(names)[0]

    def shift(doc):
        doc["camera"]["center_m"][0] += 0.3 * PART_M

    _edit(moved / first / "scene.json", shift)
    with pytest.raises(S2SError) as e:
        plan_scene_world(moved, CompileOptions())
    (p,) = e.value.problems
    assert p.code == "S2S-E165" and p.pointer == "/camera/center_m" and p.file == str(moved / first / "scene.json")

    sized = _scene_jsons(root, tmp_path / "sized")
    last = sorted(names)[-1]
    _edit(sized / last / "scene.json", lambda doc: doc["terrain"].update(size_m=[PART_M / 2, PART_M / 2]))
    with pytest.raises(S2SError) as e:
        plan_scene_world(sized, CompileOptions())
    assert [(p.code, p.pointer, p.file) for p in e.value.problems] == [
        ("S2S-E165", "/terrain/size_m", str(sized / last / "scene.json"))]

    gap = _scene_jsons(root, tmp_path / "gap")
    lost = next(n for n, ix in names.items() if ix == (1, 1))
    shutil.rmtree(gap / lost)
    out = tmp_path / "world"
    assert main(["compile", str(gap), "-o", str(out), "--quiet"]) == 1
    err = capsys.readouterr().err
    assert "S2S-E165" in err and "[[1, 1]]" in err
    assert not out.exists() and not any(tmp_path.glob(".world*"))  # nothing written


def _failing_tile_task(src, spec, build_dir, index):
    """Pass 2's task, failing at tile (1, 1) (every retry)."""
    from sketch2scene.tiles import scenes

    if tuple(index) == (1, 1):
        raise RuntimeError("injected failure of tile [1, 1]")
    return scenes.scene_tile_task(src, spec, build_dir, index)


def test_resume_reuses_the_kept_scenes_and_tiles(scenes, world, two_workers, tmp_path, monkeypatch):
    import sys

    import cloudpickle

    from sketch2scene.bundle.tiles import build_folder, completed_tiles
    from sketch2scene.tiles import scenes as scenes_mod

    cloudpickle.register_pickle_by_value(sys.modules[__name__])  # workers need not import the tests
    root, _ = scenes
    out = tmp_path / "world"
    real = scenes_mod.scene_tile_task
    monkeypatch.setattr(scenes_mod, "scene_tile_task", _failing_tile_task)
    with pytest.raises(S2SError) as e:
        compile_scenes_tiled(_args(scene=str(root), output=str(out)), CompileOptions(), cluster=two_workers)
    assert e.value.problems[0].code == "S2S-E161" and not out.exists()
    build = build_folder(out)
    done = set(completed_tiles(build))  # the tiles that finished before the failure stopped the build
    assert (1, 1) not in done and len(list((build / "passes").iterdir())) == 4
    monkeypatch.setattr(scenes_mod, "scene_tile_task", real)
    timings = tmp_path / "run.json"
    assert compile_scenes_tiled(_args(scene=str(root), output=str(out), resume=True, timings=str(timings)),
                                CompileOptions(), cluster=two_workers) == 0
    run = json.loads(timings.read_text())
    # A task already running when the failure stopped the build may still have finished
    # its tile after `done` was read: reused holds at least what was done then.
    assert done <= {tuple(ix) for ix in run["reused"]} and (1, 1) in {tuple(ix) for ix in run["computed"]}
    assert len(run["computed"]) + len(run["reused"]) == 4
    assert not [k for k in run["tile_s"] if k.startswith("scene_")]  # no scene compiled again
    files = lambda root: {p.relative_to(root).as_posix(): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}
    assert files(out) == files(world)  # interrupted and resumed: the same bytes as one build
