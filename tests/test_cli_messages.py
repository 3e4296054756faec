"""The command line's messages: every option explained, warnings grouped and counted
without naming files the user never gave, `example` refusing what it cannot build,
`codes --write` showing what it changes."""
from __future__ import annotations

import argparse
from pathlib import Path

import pytest

from sketch2scene import cli, jsonio
from sketch2scene.cli import build_parser, main
from sketch2scene.errors import Problem, codes_document
from sketch2scene.summary import group_warnings


def test_every_option_of_every_command_has_help():
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    missing = [(name, a.option_strings or a.dest) for name, parser in sub.choices.items() for a in parser._actions
               if not isinstance(a, argparse._HelpAction) and not a.help]
    assert missing == []


def _unplaced(n_small: dict[str, int], n_no_ground: int = 0) -> list[Problem]:
    out, k = [], 0
    for cat, n in n_small.items():
        for _ in range(n):
            out.append(Problem("S2S-W104", f"instance {k} ({cat}) is too small to place", file="objects.json",
                               actual=5, expected=">= 12 px"))
            k += 1
    out += [Problem("S2S-W104", f"instance {k + j} (house): no ground under it", file="objects.json")
            for j in range(n_no_ground)]
    return out


def test_warnings_are_grouped_and_counted_per_reason():
    lines = group_warnings(_unplaced({"pine": 7, "house": 2}, n_no_ground=1)
                           + [Problem("S2S-W121", "3 road stroke(s) smaller than 6.0 m^2 ignored", actual=3)])
    assert lines[0] == "S2S-W104 InstanceUnplaced: 9 instances under 12 px not placed (pine 7, house 2); --verbose lists them"
    assert lines[1].endswith("instance 9 (house): no ground under it")  # one of its kind: as it is
    assert lines[2].startswith("S2S-W121") and len(lines) == 3
    verbose = group_warnings(_unplaced({"pine": 7, "house": 2}), verbose=True)
    assert len(verbose) == 9 and all("is too small to place" in line for line in verbose)


def test_warnings_name_only_files_under_a_folder_the_user_gave(capsys):
    warnings = _unplaced({"pine": 1})
    cli._print_warnings(warnings, None, False)  # the sketch path's own scene folder
    err = capsys.readouterr().err
    assert "S2S-W104" in err and "objects.json" not in err
    cli._print_warnings(warnings, Path("my-scene"), False)  # compile SCENE, or sketch --keep-scene
    assert capsys.readouterr().err.startswith("my-scene/objects.json: S2S-W104")


@pytest.mark.parametrize("argv, code", [(["--resolution", "100"], "S2S-E020"), (["--resolution", "5000"], "S2S-E020"),
                                        (["--layers", "0"], "S2S-E003"), (["--layers", "33"], "S2S-E003")])
def test_example_refuses_what_it_cannot_build_before_writing(tmp_path, capsys, argv, code):
    out = tmp_path / "ex"
    assert main(["example", "-o", str(out), *argv]) == 1
    err = capsys.readouterr().err
    assert code in err and "nothing was written" in err
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_example_default_is_valid(tmp_path, capsys):
    assert main(["example", "-o", str(tmp_path / "ex")]) == 0
    assert main(["validate", str(tmp_path / "ex")]) == 0


def test_codes_write_prints_a_diff_and_writes_only_changes(tmp_path, monkeypatch, capsys):
    (tmp_path / "schemas").mkdir()
    (tmp_path / "unity_package" / "Runtime" / "Core").mkdir(parents=True)
    json_path = tmp_path / "schemas" / "error-codes.json"
    json_path.write_text(codes_document().replace("S2S-E020", "S2S-E999", 1))
    monkeypatch.setattr(jsonio, "schemas_dir", lambda: tmp_path / "schemas")
    assert main(["codes", "--write"]) == 0
    out = capsys.readouterr().out
    assert "--- a/schemas/error-codes.json" in out and '-      "code": "S2S-E999"' in out
    assert '+      "code": "S2S-E020"' in out and json_path.read_text() == codes_document()
    assert "ErrorCodes.cs: written" in out
    stamps = [p.stat().st_mtime_ns for p in (json_path, tmp_path / "unity_package" / "Runtime" / "Core" / "ErrorCodes.cs")]
    assert main(["codes", "--write"]) == 0
    out = capsys.readouterr().out
    assert "nothing to write" in out and "---" not in out
    assert [p.stat().st_mtime_ns for p in (json_path, tmp_path / "unity_package" / "Runtime" / "Core" / "ErrorCodes.cs")] == stamps


def test_output_piped_into_a_reader_that_stops_ends_quietly(tmp_path):
    """`sketch2scene info B --json | head -1`: no error report when head goes away."""
    import os
    import subprocess
    import sys

    assert main(["example", "-o", str(tmp_path / "b"), "--resolution", "33"]) == 0
    root = Path(__file__).resolve().parents[1]
    env = dict(os.environ, PYTHONPATH=str(root / "compiler") + os.pathsep + os.environ.get("PYTHONPATH", ""))
    proc = subprocess.Popen([sys.executable, "-c", "import sys; from sketch2scene.cli import main; sys.exit(main(sys.argv[1:]))",
                             "info", str(tmp_path / "b"), "--json"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
    proc.stdout.read(1)
    proc.stdout.close()  # the reader goes away after one byte
    err = proc.stderr.read().decode()
    rc = proc.wait(120)
    assert rc in (0, 141) and "S2S-" not in err and "Traceback" not in err, (rc, err)


def test_exports_report_their_stages(tmp_path, capsys):
    """export-usd, export-unreal and export-gltf run under the stage progress (a line
    per stage, and the heartbeat while one runs long)."""
    assert main(["example", "-o", str(tmp_path / "b"), "--resolution", "33"]) == 0
    capsys.readouterr()
    for argv, stage in ((["export-usd", str(tmp_path / "b"), "-o", str(tmp_path / "s.usda"), "--check"], "check"),
                        (["export-unreal", str(tmp_path / "b"), "-o", str(tmp_path / "ue")], "unreal"),
                        (["export-gltf", str(tmp_path / "b"), "-o", str(tmp_path / "g.glb")], "gltf")):
        assert main(argv) == 0
        err = capsys.readouterr().err
        assert "done read" in err and f"done {stage}" in err, err
