"""Readers during a rewrite see the old bundle or the new one, never a mix: validate
in a loop while another process keeps replacing the same bundle, then kill that
process at a random point and check again."""
from __future__ import annotations

import signal
import subprocess
import sys
import time

import numpy as np

from sketch2scene.bundle.writer import serialize, write_bundle
from sketch2scene.examples import example_bundle
from sketch2scene.bundle.validate import check_bundle

WRITER = r"""
import sys
from pathlib import Path
from sketch2scene.bundle.writer import write_bundle
from sketch2scene.examples import example_bundle
bundles = [example_bundle(seed=s, resolution=65, n_layers=2) for s in (1, 2)]
print("ready", flush=True)
k = 0
while True:
    write_bundle(bundles[k % 2], Path(sys.argv[1]))
    k += 1
"""


def test_validate_during_repeated_rewrites_and_a_kill(tmp_path):
    target = tmp_path / "b"
    write_bundle(example_bundle(seed=1, resolution=65, n_layers=2), target)
    manifests = {serialize(example_bundle(seed=s, resolution=65, n_layers=2))["manifest.json"] for s in (1, 2)}
    proc = subprocess.Popen([sys.executable, "-c", WRITER, str(target)], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "ready"
        seen = set()
        for _ in range(12):
            ctx = check_bundle(target)
            assert [p.format() for p in ctx.problems] in ([], [p.format() for p in ctx.problems if p.code == "S2S-E019"])
            if not ctx.problems:
                seen.add(ctx.placements is not None)
        time.sleep(float(np.random.default_rng(0).uniform(0.05, 0.5)))
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    assert check_bundle(target).problems == []
    assert (target / "manifest.json").read_bytes() in manifests
    write_bundle(example_bundle(seed=1, resolution=65, n_layers=2), target)  # removes a killed run's leftovers
    assert sorted(p.name for p in tmp_path.iterdir()) == ["b"]
