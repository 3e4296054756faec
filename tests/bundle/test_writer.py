import json

import numpy as np
import pytest

from sketch2scene.bundle.reader import read_bundle
from sketch2scene.bundle.writer import serialize, write_bundle, write_files
from sketch2scene.errors import S2SError
from sketch2scene.examples import example_bundle


@pytest.mark.parametrize("kwargs", [dict(), dict(resolution=33, n_layers=1), dict(resolution=129, n_layers=9),
                                    dict(n_prefabs=0, n_trees=0, with_details=False, with_water=False)])
def test_round_trip_model_files_model(tmp_path, kwargs):
    model = example_bundle(seed=7, **kwargs)
    files = write_bundle(model, tmp_path / "b")
    back = read_bundle(tmp_path / "b")
    assert np.array_equal(back.terrain.heights, model.terrain.heights)
    assert np.array_equal(back.terrain.splat, model.terrain.splat)
    assert [d.name for d in back.details] == [d.name for d in model.details]
    for a, b in zip(back.details, model.details):
        assert np.array_equal(a.density, b.density)
    assert len(back.trees) == len(model.trees) and len(back.prefabs) == len(model.prefabs)
    for a, b in zip(back.prefabs, model.prefabs):
        assert np.allclose(a.position_m, b.position_m, atol=1e-6)
        assert np.allclose(a.rotation_xyzw, b.rotation_xyzw, atol=1e-6)
    assert back.blobs.keys() == model.blobs.keys()
    # files -> model -> files is byte-identical.
    assert serialize(back) == files


def test_two_builds_are_byte_identical(tmp_path):
    write_bundle(example_bundle(seed=11), tmp_path / "a")
    write_bundle(example_bundle(seed=11), tmp_path / "b")
    listing = lambda root: {p.relative_to(root).as_posix(): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}
    assert listing(tmp_path / "a") == listing(tmp_path / "b")


def test_failure_halfway_keeps_old_bundle_and_leaves_no_temp(tmp_path):
    target = tmp_path / "b"
    write_bundle(example_bundle(seed=1), target)
    before = (target / "manifest.json").read_bytes()
    files = serialize(example_bundle(seed=2))
    with pytest.raises(RuntimeError):
        write_files(files, target, _fail_after=len(files) // 2)
    assert (target / "manifest.json").read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["b"]
    read_bundle(target)  # still a valid bundle


def test_failure_on_first_build_leaves_nothing(tmp_path):
    with pytest.raises(RuntimeError):
        write_files(serialize(example_bundle()), tmp_path / "b", _fail_after=3)
    assert list(tmp_path.iterdir()) == []


def test_replaces_existing_bundle(tmp_path):
    target = tmp_path / "b"
    write_bundle(example_bundle(seed=1), target)
    write_bundle(example_bundle(seed=2, n_trees=3), target)
    assert len(read_bundle(target).trees) == 3
    assert sorted(p.name for p in tmp_path.iterdir()) == ["b"]


def test_refuses_to_replace_a_folder_that_is_not_a_bundle(tmp_path):
    target = tmp_path / "precious"
    target.mkdir()
    (target / "thesis.tex").write_text("do not lose me")
    with pytest.raises(S2SError) as err:
        write_bundle(example_bundle(), target)
    assert err.value.problems[0].code == "S2S-E902"
    assert (target / "thesis.tex").read_text() == "do not lose me"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["precious"]


def test_manifest_lists_every_other_file(bundle_dir):
    manifest = json.loads((bundle_dir / "manifest.json").read_text())
    on_disk = {p.relative_to(bundle_dir).as_posix() for p in bundle_dir.rglob("*") if p.is_file()}
    assert set(manifest["files"]) == on_disk - {"manifest.json"}


KILL_SCRIPT = r"""
import sys
from pathlib import Path
from sketch2scene.bundle.writer import write_bundle
from sketch2scene.examples import example_bundle
write_bundle(example_bundle(seed=int(sys.argv[2]), resolution=513, n_layers=8), Path(sys.argv[1]))
"""


def _manifest(root):
    return (root / "manifest.json").read_bytes()


def test_sigkill_leaves_old_or_new_bundle_and_next_run_cleans_up(tmp_path):
    import signal
    import subprocess
    import sys
    import time

    from sketch2scene.bundle.validate import validate_bundle

    target = tmp_path / "b"
    write_bundle(example_bundle(seed=1, resolution=513, n_layers=8), target)
    old = _manifest(target)
    new = serialize(example_bundle(seed=2, resolution=513, n_layers=8))["manifest.json"]
    rng = np.random.default_rng(0)
    for delay in rng.uniform(0.3, 3.0, size=6):
        proc = subprocess.Popen([sys.executable, "-c", KILL_SCRIPT, str(target), "2"])
        time.sleep(float(delay))
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        assert validate_bundle(target) == []
        assert _manifest(target) in (old, new)
        write_bundle(example_bundle(seed=1, resolution=513, n_layers=8), target)  # back to old; cleans leftovers
        assert sorted(p.name for p in tmp_path.iterdir()) == ["b"]


def test_concurrent_builds_end_with_one_complete_bundle(tmp_path):
    import subprocess
    import sys

    from sketch2scene.bundle.validate import validate_bundle

    target = tmp_path / "b"
    procs = [subprocess.Popen([sys.executable, "-c", KILL_SCRIPT, str(target), str(seed)]) for seed in (3, 4)]
    assert [p.wait() for p in procs] == [0, 0]
    assert validate_bundle(target) == []
    candidates = {serialize(example_bundle(seed=s, resolution=513, n_layers=8))["manifest.json"] for s in (3, 4)}
    assert _manifest(target) in candidates
    assert sorted(p.name for p in tmp_path.iterdir()) == ["b"]


def test_failing_writer_like_a_full_disk_keeps_the_old_bundle(tmp_path, monkeypatch):
    import builtins

    target = tmp_path / "b"
    write_bundle(example_bundle(seed=1), target)
    before = _manifest(target)
    real_open = builtins.open
    count = {"n": 0}

    def full_disk_open(path, mode="r", *a, **k):
        fh = real_open(path, mode, *a, **k)
        if "w" in mode and ".tmp-" in str(path):
            count["n"] += 1
            if count["n"] > 3:
                fh.close()
                raise OSError(28, "No space left on device", str(path))
        return fh

    monkeypatch.setattr(builtins, "open", full_disk_open)
    with pytest.raises(S2SError) as err:
        write_bundle(example_bundle(seed=2), target)
    assert err.value.problems[0].code == "S2S-E904"
    monkeypatch.undo()
    assert _manifest(target) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["b"]


def test_heightmap_copies_round_trip_and_read_independently(tmp_path):
    """--heightmap-format png16,exr: the PNG read by OpenCV holds the RAW's codes with
    the top row north; the EXR read by OpenEXR holds world meters; the bundle reads
    back with its copies and writes the same bytes again."""
    import cv2
    import OpenEXR

    from sketch2scene.cli import main

    assert main(["example", "-o", str(tmp_path / "b"), "--resolution", "33", "--heightmap-format", "png16",
                 "--heightmap-format", "exr,raw16"]) == 0
    m = json.loads((tmp_path / "b" / "manifest.json").read_text())
    t = m["terrain"]
    assert [(c["path"], c["encoding"], c["resolution"]) for c in t["heightmap_copies"]] == [
        ("terrain/heightmap.png", "png16", 33), ("terrain/heightmap.exr", "exr32f", 33)]
    raw = np.frombuffer((tmp_path / "b" / "terrain/heightmap.r16").read_bytes(), "<u2").reshape(33, 33)
    png = cv2.imread(str(tmp_path / "b" / "terrain/heightmap.png"), cv2.IMREAD_UNCHANGED)
    assert png.dtype == np.uint16 and png.shape == (33, 33)
    np.testing.assert_array_equal(png[::-1], raw)
    with OpenEXR.File(str(tmp_path / "b" / "terrain/heightmap.exr")) as f:
        assert list(f.channels()) == ["R"]
        exr = f.channels()["R"].pixels
    assert exr.dtype == np.float32
    want = t["position"][1] + raw / 65535.0 * t["size"][1]
    np.testing.assert_allclose(exr[::-1], want, rtol=0, atol=1e-5)
    back = read_bundle(tmp_path / "b")
    assert back.terrain.heightmap_copies == ("png16", "exr32f")
    files = serialize(back)
    assert files["terrain/heightmap.exr"] == (tmp_path / "b" / "terrain/heightmap.exr").read_bytes()
    assert files["manifest.json"] == (tmp_path / "b" / "manifest.json").read_bytes()
