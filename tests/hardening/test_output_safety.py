"""Never destroy what the tool did not write, and one error path for the environment:
every fault ends in one line with a stable code, exit 1, the old bundle intact and no
temporary folder left."""
from __future__ import annotations

import errno
import json
import os
import subprocess

import pytest

from sketch2scene.bundle import writer
from sketch2scene.bundle.writer import is_bundle_folder, write_bundle
from sketch2scene.examples import example_bundle
from tests.hardening.faults import run_cli, snapshot, tiny_tmpfs


def _example(tmp_path, name="b", seed=1, resolution=33):
    target = tmp_path / name
    write_bundle(example_bundle(seed=seed, resolution=resolution, n_layers=1), target)
    return target


def test_a_users_folder_with_its_own_manifest_is_refused_and_untouched(tmp_path, capsys):
    proj = tmp_path / "project"
    (proj / "src").mkdir(parents=True)
    (proj / "manifest.json").write_text(json.dumps({"manifest_version": 3, "name": "my extension"}))
    (proj / "src" / "app.js").write_text("console.log('mine')")
    before = snapshot(tmp_path)
    run_cli(["example", "-o", proj], capsys, rc=1, code="S2S-E902")
    assert snapshot(tmp_path) == before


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


@pytest.mark.parametrize("kind", ["file", "symlink-to-bundle", "symlink-to-nothing"])
def test_outputs_that_are_files_or_links_are_refused(tmp_path, capsys, kind):
    real = _example(tmp_path, "real")
    out = tmp_path / "out"
    if kind == "file":
        out.write_text("mine")
    elif kind == "symlink-to-bundle":
        out.symlink_to(real)
    else:
        out.symlink_to(tmp_path / "nowhere")
    before = snapshot(tmp_path)
    run_cli(["example", "-o", out], capsys, rc=1, code="S2S-E902")
    assert snapshot(tmp_path) == before


@pytest.mark.parametrize("name", ["*", "?", "[b]", ".notes"])
def test_output_names_never_glob_the_users_siblings(tmp_path, capsys, name):
    for sibling in (".notes.tmp-draft", ".b.tmp-x", ".s2s.tmp-0123", ".s2s.tmp-" + "0" * 31 + "g"):
        (tmp_path / sibling).mkdir()
        (tmp_path / sibling / "keep.txt").write_text("mine")
    before = snapshot(tmp_path)
    run_cli(["example", "-o", tmp_path / name], capsys, rc=0)
    run_cli(["example", "-o", tmp_path / name], capsys, rc=0)
    after = snapshot(tmp_path)
    assert {k: v for k, v in after.items() if k != name and not k.startswith(name + "/")} == before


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


FAULTS = {
    "ENOSPC": "S2S-E904", "EDQUOT": "S2S-E904", "EROFS": "S2S-E905", "EACCES": "S2S-E906", "EPERM": "S2S-E906",
    "EIO": "S2S-E911", "ENAMETOOLONG": "S2S-E908", "ELOOP": "S2S-E909", "EISDIR": "S2S-E907",
}


WHERE = ["open", "fsync", "mkdir", "exchange"]


@pytest.mark.parametrize("name,where", [(n, WHERE[k % len(WHERE)]) for k, n in enumerate(sorted(FAULTS))])
def test_environment_faults_while_publishing_keep_the_old_bundle(tmp_path, capsys, monkeypatch, name, where):
    target = _example(tmp_path)
    before = snapshot(tmp_path)
    num = getattr(errno, name)

    def boom(*a, **k):
        raise OSError(num, os.strerror(num), str(a[0]) if a else None)

    if where == "open":
        monkeypatch.setattr(writer, "open", boom, raising=False)
    elif where == "fsync":
        monkeypatch.setattr(writer.os, "fsync", boom)
    elif where == "mkdir":
        monkeypatch.setattr(writer.os, "mkdir", boom)
    else:
        monkeypatch.setattr(writer, "_exchange", boom)
    err = run_cli(["example", "-o", target, "--seed", "5"], capsys, rc=1, code=FAULTS[name])
    monkeypatch.undo()
    assert len(err.strip().splitlines()) == 1 and str(target) in err
    assert snapshot(tmp_path) == before


def test_a_full_tmpfs_keeps_the_old_bundle(tmp_path, capsys):
    with tiny_tmpfs(tmp_path / "disk", "4m") as disk:
        target = disk / "b"
        write_bundle(example_bundle(seed=1, resolution=33, n_layers=1), target)
        before = snapshot(disk)
        run_cli(["example", "-o", target, "--resolution", "2049"], capsys, rc=1, code="S2S-E904")
        assert snapshot(disk) == before


def test_a_read_only_tmpfs_keeps_the_old_bundle(tmp_path, capsys):
    with tiny_tmpfs(tmp_path / "disk", "4m") as disk:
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


@pytest.mark.parametrize("argv", [
    ["example", "--resolution", "0"], ["example", "--resolution", "8193"], ["example", "--layers", "1000"],
    ["sketch", "x.png", "--azimuth", "nan"], ["sketch", "x.png", "--size-m", "inf"], ["compile", "s", "--water-depth", "nan"],
    ["compile", "s", "--water-depth=-1e999"], ["export-usd", "b", "--texel-m", "nan"], ["export-usd", "b", "--terrain-lod", "10000"],
    ["export-usd", "b", "--tile-quads", "1"], ["synth", "--size", "0"], ["synth", "--size", "-5"], ["synth", "--elevation", "nan"],
])
def test_numeric_options_out_of_range_or_not_finite(tmp_path, capsys, argv):
    run_cli([*argv, "-o", tmp_path / "out"], capsys, rc=2, code="S2S-E912")
    assert list(tmp_path.iterdir()) == []


def test_usd_export_never_removes_a_users_texture_folder(tmp_path, capsys):
    b = _example(tmp_path)
    mine = tmp_path / "scene_textures"
    (mine / "sub").mkdir(parents=True)
    (mine / "sub" / "a.psd").write_text("mine")
    before = snapshot(tmp_path)
    run_cli(["export-usd", b, "-o", tmp_path / "scene.usda", "--texel-m", "4"], capsys, rc=1, code="S2S-E902")
    assert snapshot(tmp_path) == before
