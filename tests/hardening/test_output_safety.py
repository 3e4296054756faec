"""Never destroy what the tool did not write; a real full or read-only disk (a tiny
tmpfs) keeps the old bundle. The generated cases (users' folders, links, globs,
monkeypatched errnos, numeric options) are in tests/hardening/fuzz."""
from __future__ import annotations

import os
import subprocess


from sketch2scene.bundle.writer import is_bundle_folder, write_bundle
from sketch2scene.examples import example_bundle
from tests.hardening.faults import run_cli, snapshot, tiny_tmpfs


def _example(tmp_path, name="b", seed=1, resolution=33):
    target = tmp_path / name
    write_bundle(example_bundle(seed=seed, resolution=resolution, n_layers=1), target)
    return target


def test_a_bundle_with_a_users_file_added_is_not_a_bundle(tmp_path, capsys):
    target = _example(tmp_path)
    (target / "notes.txt").write_text("mine")
    assert not is_bundle_folder(target)
    before = snapshot(tmp_path)
    run_cli(["example", "-o", target], capsys, rc=1, code="S2S-E902")
    assert snapshot(tmp_path) == before


def test_a_bundle_with_unity_metas_and_an_empty_folder_are_replaced(tmp_path, capsys):
    target = _example(tmp_path)
    (target / "manifest.json.meta").write_text("guid: 0")
    (tmp_path / "empty").mkdir()
    run_cli(["example", "-o", target], capsys, rc=0)
    run_cli(["example", "-o", tmp_path / "empty"], capsys, rc=0)
    assert sorted(os.listdir(tmp_path)) == ["b", "empty"]


def test_a_folder_named_like_our_temp_but_holding_user_data_survives(tmp_path, capsys):
    fake = tmp_path / (".s2s.tmp-" + "a" * 32)
    fake.mkdir()
    (fake / "thesis.tex").write_text("mine")
    killed = tmp_path / (".s2s.tmp-" + "b" * 32)  # a killed run's leftover: marker inside
    killed.mkdir()
    (killed / ".sketch2scene-partial").write_bytes(b"")
    (killed / "terrain").mkdir()
    run_cli(["example", "-o", tmp_path / "b"], capsys, rc=0)
    assert (fake / "thesis.tex").read_text() == "mine"
    assert not killed.exists()


def test_bundle_folder_follows_the_umask(tmp_path, capsys):
    old = os.umask(0o022)
    try:
        run_cli(["example", "-o", tmp_path / "b"], capsys, rc=0)
    finally:
        os.umask(old)
    assert (tmp_path / "b").stat().st_mode & 0o777 == 0o755
    assert (tmp_path / "b" / "terrain").stat().st_mode & 0o777 == 0o755
    assert (tmp_path / "b" / "manifest.json").stat().st_mode & 0o777 == 0o644


def test_a_full_tmpfs_keeps_the_old_bundle(tmp_path, capsys):
    with tiny_tmpfs(tmp_path / "disk", "2m") as disk:  # the old bundle takes 1.3 MB, the new one 4.7 MB
        target = disk / "b"
        write_bundle(example_bundle(seed=1, resolution=33, n_layers=1), target)
        before = snapshot(disk)
        run_cli(["example", "-o", target], capsys, rc=1, code="S2S-E904")
        assert snapshot(disk) == before


def test_a_read_only_tmpfs_keeps_the_old_bundle(tmp_path, capsys):
    with tiny_tmpfs(tmp_path / "disk", "2m") as disk:
        target = disk / "b"
        write_bundle(example_bundle(seed=1, resolution=33, n_layers=1), target)
        before = snapshot(disk)
        subprocess.run(["mount", "-o", "remount,ro", str(disk)], check=True)
        run_cli(["example", "-o", target], capsys, rc=1, code="S2S-E905")
        run_cli(["example", "-o", disk / "new"], capsys, rc=1, code="S2S-E905")
        assert snapshot(disk) == before


def test_paths_that_are_wrong_kinds_or_too_long(tmp_path, capsys):
    (tmp_path / "file").write_text("x")
    run_cli(["example", "-o", tmp_path / "file" / "b"], capsys, rc=1, code="S2S-E902")
    run_cli(["example", "-o", tmp_path / ("x" * 300)], capsys, rc=1, code="S2S-E908")
    loop = tmp_path / "loop"
    loop.symlink_to(loop)
    run_cli(["example", "-o", loop / "b"], capsys, rc=1, code="S2S-E909")
    run_cli(["validate", loop], capsys, rc=1)
    b = _example(tmp_path)
    run_cli(["export-usd", b, "-o", tmp_path / "dir.usda", "--texel-m", "4"], capsys, rc=0)
    (tmp_path / "adir.usda").mkdir()
    run_cli(["export-usd", b, "-o", tmp_path / "adir.usda"], capsys, rc=1, code="S2S-E902")
    (tmp_path / "t").mkdir()
    run_cli(["example", "-o", tmp_path / "t" / "b"], capsys, rc=0)


def test_usd_export_never_removes_a_users_texture_folder(tmp_path, capsys):
    b = _example(tmp_path)
    mine = tmp_path / "scene_textures"
    (mine / "sub").mkdir(parents=True)
    (mine / "sub" / "a.psd").write_text("mine")
    before = snapshot(tmp_path)
    run_cli(["export-usd", b, "-o", tmp_path / "scene.usda", "--texel-m", "4"], capsys, rc=1, code="S2S-E140")
    assert snapshot(tmp_path) == before


def test_numba_cache_falls_back_to_a_private_folder_when_nothing_is_writable(tmp_path):
    # As root every folder is writable, so the unwritable package folder and home are
    # simulated (os.access says no); then the kernels are cached in a private folder.
    import sys

    code = ("import os; real = os.access; os.access = lambda p, m, **k: False if m & os.W_OK else real(p, m, **k); "
            "import sketch2scene; d = os.environ.get('NUMBA_CACHE_DIR', ''); "
            "print(d, os.path.isdir(d), oct(os.stat(d).st_mode & 0o777))")
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "XDG_CACHE_HOME")}
    env["HOME"] = str(tmp_path / "no-home")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout.split()
    assert "sketch2scene-numba-" in out[0] and out[1:] == ["True", "0o700"]
    assert not os.path.exists(out[0]), "removed at exit"
