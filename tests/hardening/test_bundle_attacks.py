"""Bundles as attack surface: `export-usd` (like `validate` and the C# core, see
tests/bundle/validate and tests/unity_package) refuses every broken bundle with its code
before writing anything."""
from __future__ import annotations

import pytest

from sketch2scene.bundle.writer import write_bundle
from sketch2scene.cli import main
from sketch2scene.examples import example_bundle
from tests.bundle.validate.test_rules import CASES


@pytest.mark.parametrize("code", sorted(CASES))
def test_export_usd_refuses_broken_bundles(tmp_path, code, capsys):
    root = tmp_path / "bundle"
    write_bundle(example_bundle(seed=3), root)
    CASES[code](root)
    out = tmp_path / "out" / "scene.usdc"
    assert main(["export-usd", str(root), "-o", str(out)]) == 1
    assert code in capsys.readouterr().err
    assert not (tmp_path / "out").exists()
