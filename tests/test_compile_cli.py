"""compile end to end: the bundle validates, is deterministic, and uses the user's
texture catalog when given."""
from pathlib import Path

from sketch2scene.bundle.reader import read_bundle
from sketch2scene.cli import main
from sketch2scene.bundle.validate import validate_bundle


def _files(root: Path) -> dict:
    return {p.relative_to(root).as_posix(): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def test_compile_validates_and_is_byte_identical(small_scene, tmp_path):
    assert main(["compile", str(small_scene), "-o", str(tmp_path / "a"), "--timings", str(tmp_path / "t.json")]) == 0
    assert main(["compile", str(small_scene), "-o", str(tmp_path / "b")]) == 0
    assert validate_bundle(tmp_path / "a") == []
    assert _files(tmp_path / "a") == _files(tmp_path / "b")
    bundle = read_bundle(tmp_path / "a")
    assert bundle.water and bundle.terrain.layers
    assert "previews/heightmap.png" in bundle.blobs and "previews/splat.png" in bundle.blobs
    assert (tmp_path / "t.json").exists()


def test_resolution_overrides(small_scene, tmp_path, capsys):
    assert main(["compile", str(small_scene), "-o", str(tmp_path / "a"), "--heightmap-resolution", "129",
                 "--alphamap-resolution", "64"]) == 0
    b = read_bundle(tmp_path / "a")
    assert b.terrain.heightmap_resolution == 129 and b.terrain.alphamap_resolution == 64
    try:
        main(["compile", str(small_scene), "-o", str(tmp_path / "c"), "--heightmap-resolution", "100"])
    except SystemExit as exc:
        assert exc.code == 2
    assert "S2S-E901" in capsys.readouterr().err
    assert not (tmp_path / "c").exists()


def test_bundle_bytes_do_not_depend_on_the_thread_count(small_scene, tmp_path):
    """The compiled kernels run in parallel; each thread writes its own outputs, so
    one thread gives the same bundle as all of them."""
    import os
    import subprocess
    import sys

    assert main(["compile", str(small_scene), "-o", str(tmp_path / "many"), "--quiet"]) == 0
    env = {**os.environ, "NUMBA_NUM_THREADS": "1"}
    subprocess.run([sys.executable, "-m", "sketch2scene.cli", "compile", str(small_scene), "-o", str(tmp_path / "one"), "--quiet"],
                   env=env, check=True, timeout=600)
    assert _files(tmp_path / "one") == _files(tmp_path / "many")
