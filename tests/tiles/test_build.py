"""Tiled worlds built on Dask: seams bit-equal (read back from the RAW files),
the same bytes on one worker and two, scene folders, --resume after a SIGKILL of
the whole build, a worker killed mid-build."""
from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import sketch2scene
from sketch2scene.defaults import CompileOptions, SketchOptions, sketch_resolutions
from sketch2scene.sketch.files import load_sketch
from sketch2scene.synth.sketches import save_sketch
from sketch2scene.tiles import schedule
from sketch2scene.tiles.commands import compile_tiled, sketch_tiled
from sketch2scene.tiles.sketch import plan_sketch_world
from sketch2scene.bundle.validate import validate_bundle

SIZE_M = 60.0
GRID = (4, 4)
R = 33


def _opts() -> SketchOptions:
    return SketchOptions(view="top", terrain_size_m=SIZE_M, grid_resolution=sketch_resolutions(SIZE_M)[0], seed=4)


@pytest.fixture(scope="module")
def sketch_png(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("tiles") / "village.png"
    save_sketch(path, "river_village", 128, 1, True)
    return path


@pytest.fixture(scope="module")
def planned(sketch_png):
    opts = _opts()
    return plan_sketch_world(load_sketch(sketch_png, opts), opts, CompileOptions(), GRID, R)


@pytest.fixture(scope="module")
def world2(planned, two_workers, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("w2") / "world"
    run = schedule.build_world(out, planned.spec, schedule.sketch_tile_task, planned.source, cluster=two_workers)
    assert sorted(run.computed) == sorted(planned.spec.indices()) and run.reused == []
    return out


def _errors(root: Path) -> list:
    return [p for p in validate_bundle(root) if p.is_error]


def _raw_tiles(root: Path) -> tuple[dict, int]:
    """(i, j) -> uint16 (R, R) read straight from the RAW files the manifest lists."""
    m = json.loads((root / "manifest.json").read_text())
    t = m["terrain"]
    out = {}
    for entry in t["tiles"]:
        r = entry["heightmap"]["resolution"]
        out[tuple(entry["index"])] = np.fromfile(root / entry["heightmap"]["path"], dtype="<u2").reshape(r, r)
    return out, t["tile_grid"]["count"]


def _assert_seams(root: Path) -> None:
    tiles, (n, m) = _raw_tiles(root)
    assert sorted(tiles) == sorted((i, j) for i in range(n) for j in range(m))
    for (i, j), h in tiles.items():
        assert h.min() < h.max()  # real relief, not a flat fill that would match trivially
        if (i + 1, j) in tiles:
            assert np.array_equal(h[:, -1], tiles[(i + 1, j)][:, 0]), f"east edge of {(i, j)}"
        if (i, j + 1) in tiles:
            assert np.array_equal(h[-1, :], tiles[(i, j + 1)][0, :]), f"north edge of {(i, j)}"


def _files(root: Path) -> dict[str, bytes]:
    return {p.relative_to(root).as_posix(): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def test_sketch_world_validates_and_its_seams_are_bit_equal(world2):
    assert _errors(world2) == []
    _assert_seams(world2)
    placements = json.loads((world2 / "placements.json").read_text())
    assert placements["trees"] and all("tile" in t for t in placements["trees"])


def test_one_worker_and_two_give_the_same_bytes(planned, world2, tmp_path):
    one = schedule.connect(workers=1)
    try:
        assert one.n_workers() == 1
        out = tmp_path / "world1"
        schedule.build_world(out, planned.spec, schedule.sketch_tile_task, planned.source, cluster=one)
    finally:
        one.close()
    assert _files(out) == _files(world2)


def _killing_task(source, spec, build_dir, index):
    """The tile task, but the first attempt at tile (1, 0) kills its worker process."""
    marker = Path(build_dir).parent / "killed-once"
    if tuple(index) == (1, 0) and not marker.exists():
        marker.write_text(str(os.getpid()))
        os.kill(os.getpid(), signal.SIGKILL)
    return schedule.sketch_tile_task(source, spec, build_dir, index)


def test_a_worker_killed_mid_build_still_gives_the_valid_world(planned, world2, two_workers, tmp_path):
    import cloudpickle

    cloudpickle.register_pickle_by_value(sys.modules[__name__])  # workers need not import the tests
    out = tmp_path / "world"
    run = schedule.build_world(out, planned.spec, _killing_task, planned.source, cluster=two_workers)
    assert (tmp_path / "killed-once").is_file()  # the kill did happen, inside the tile's task
    assert sorted(run.computed) == sorted(planned.spec.indices())
    assert _errors(out) == []
    assert _files(out) == _files(world2)


def _args(**kw) -> argparse.Namespace:
    base = dict(tiles="2x2", tile_resolution=None, workers=None, scheduler=None, resume=False, quiet=True, timings=None)
    return argparse.Namespace(**{**base, **kw})


def test_world_from_a_scene_folder(small_scene, two_workers, tmp_path):
    from sketch2scene.defaults import TerrainOptions

    out = tmp_path / "world"
    compile_tiled(_args(scene=str(small_scene), output=str(out), tile_resolution=65),
                  CompileOptions(terrain=TerrainOptions()), cluster=two_workers)
    assert _errors(out) == []
    _assert_seams(out)
    tiles, count = _raw_tiles(out)
    assert count == [2, 2] and tiles[(0, 0)].shape == (65, 65)


def _cli(*argv: str) -> list[str]:
    return [sys.executable, "-c", "import sys; from sketch2scene.cli import main; sys.exit(main(sys.argv[1:]))", *argv]


def test_resume_after_sigkill_recomputes_only_the_missing_tiles(sketch_png, planned, world2, two_workers, tmp_path):
    from sketch2scene.bundle.tiles import build_folder, completed_tiles

    out = tmp_path / "world"
    build = build_folder(out)
    env = {**os.environ, "PYTHONPATH": str(Path(sketch2scene.__file__).parents[1])}
    argv = ["sketch", str(sketch_png), "-o", str(out), "--view", "top", "--size-m", str(SIZE_M), "--seed", "4",
            "--tiles", f"{GRID[0]}x{GRID[1]}", "--tile-resolution", str(R), "--workers", "1", "--quiet"]
    proc = subprocess.Popen(_cli(*argv), env=env, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 120
        while not [p for p in (build / "tiles").glob("*_*/tile.json") if not p.parent.name.startswith(".")]:
            assert proc.poll() is None, proc.stderr.read().decode()
            assert time.monotonic() < deadline
            time.sleep(0.005)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the whole build: client, scheduler, nanny, worker
        proc.wait()
    assert not (out / "manifest.json").exists()  # nothing published
    done = completed_tiles(build)
    assert 0 < len(done) < GRID[0] * GRID[1]
    mtimes = {ix: (build / f"tiles/{ix[0]}_{ix[1]}/tile.json").stat().st_mtime_ns for ix in done}

    # The command line's plan of the same sketch, seed and grid is the fixture's.
    run = schedule.build_world(out, planned.spec, schedule.sketch_tile_task, planned.source, resume=True,
                               cluster=two_workers)
    assert sorted(run.reused) == sorted(done)
    assert sorted(run.computed) == sorted(set(planned.spec.indices()) - set(done))
    for ix, t in mtimes.items():  # the complete tiles were not written again
        assert (out / f"tiles/{ix[0]}_{ix[1]}/tile.json").stat().st_mtime_ns == t
    assert _errors(out) == []
    assert _files(out) == _files(world2)  # tiles of a killed 1-worker build + a 2-worker resume: the same bytes


def test_resume_on_the_command_line_reports_the_reused_tiles(sketch_png, planned, world2, two_workers, tmp_path):
    import shutil

    from sketch2scene.bundle.tiles import build_folder

    out = tmp_path / "world"
    build = build_folder(out)
    (build / "tiles").mkdir(parents=True)
    shutil.copytree(world2 / "tiles" / "0_0", build / "tiles" / "0_0")
    (build / "tiles" / ".s2s-tile-tmp-1_0-0123456789abcdef").mkdir()  # a killed worker's half-written tile
    # What an interrupted build of the same inputs leaves (the command line's plan is the fixture's).
    (build / schedule.INPUTS_MARK).write_text(schedule.inputs_digest(planned.spec, planned.source) + "\n")
    timings = tmp_path / "run.json"
    sketch_tiled(_args(sketch=str(sketch_png), output=str(out), tiles=f"{GRID[0]}x{GRID[1]}", tile_resolution=R,
                       resume=True, timings=str(timings), legend=None, channels=None, keep_scene=None, watch=False,
                       heightmap_resolution=None, heightmap_format=None),
                 _opts(), CompileOptions(seed=4), cluster=two_workers)
    got = json.loads(timings.read_text())
    assert got["reused"] == [[0, 0]] and len(got["computed"]) == GRID[0] * GRID[1] - 1
    assert _files(out) == _files(world2)


def test_batch_sends_one_task_per_input_to_a_scheduler(sketch_png, small_scene, two_workers, tmp_path):
    from sketch2scene.tiles.commands import batch

    out = tmp_path / "out"
    args = argparse.Namespace(inputs=[str(small_scene), str(sketch_png)], output=str(out), workers=None,
                              scheduler=two_workers.address, resume=False, quiet=True)  # --scheduler tcp://...
    sketch_opts = SketchOptions(view="top", terrain_size_m=30.0, grid_resolution=129, render_px=128, seed=0)
    assert batch(args, sketch_opts, CompileOptions()) == 0
    assert sorted(p.name for p in out.iterdir()) == sorted([small_scene.name, sketch_png.stem])
    for bundle in out.iterdir():
        assert _errors(bundle) == []
    before = (out / sketch_png.stem / "manifest.json").stat().st_mtime_ns
    args.resume = True
    assert batch(args, sketch_opts, CompileOptions()) == 0  # nothing left to do: no task, no rewrite
    assert (out / sketch_png.stem / "manifest.json").stat().st_mtime_ns == before


def test_resume_does_not_reuse_the_tiles_of_other_inputs(sketch_png, planned, world2, two_workers, tmp_path):
    import shutil
    from dataclasses import replace

    from sketch2scene.bundle.tiles import build_folder

    out = tmp_path / "world"
    build = build_folder(out)
    shutil.copytree(world2 / "tiles", build / "tiles")  # complete tiles, but of another seed's world
    (build / schedule.INPUTS_MARK).write_text(schedule.inputs_digest(planned.spec, planned.source) + "\n")
    other = replace(planned.source, seed=planned.source.seed + 1)
    run = schedule.build_world(out, planned.spec, schedule.sketch_tile_task, other, resume=True, cluster=two_workers)
    assert run.reused == [] and len(run.computed) == GRID[0] * GRID[1]
    assert not (out / schedule.INPUTS_MARK).exists()  # not a file of the world
