"""Progress lines: a stage says it is still running while it runs, even while the
main thread holds the GIL, and names the numba kernel being compiled."""
from __future__ import annotations

import time
from types import SimpleNamespace

from numba.core import event

from sketch2scene.progress import StageProgress


def _busy(seconds: float) -> None:
    end = time.perf_counter() + seconds
    while time.perf_counter() < end:  # pure Python: holds the GIL between switches
        sum(range(1000))


def test_long_stages_print_heartbeats_and_name_the_kernel_compiling(tmp_path):
    log = tmp_path / "progress.log"
    fake = SimpleNamespace(py_func=SimpleNamespace(__module__="sketch2scene.terrain.kernels", __name__="fill_holes"))
    with open(log, "w") as stream:
        with StageProgress(stream=stream, heartbeat_s=0.2) as progress:
            progress("terrain")
            with event.trigger_event("numba:compile", data={"dispatcher": fake}):
                _busy(1.5)
            progress("objects")
    lines = log.read_text().splitlines()
    beats = [line for line in lines if line.startswith("  ...  terrain")]
    assert beats, lines
    assert any("compiling numba kernel kernels.fill_holes (first run only" in line for line in beats)
    assert lines[-2].startswith("  done terrain") and lines[-1].startswith("  done objects")
    assert not any("objects" in line for line in beats)


def test_quiet_prints_nothing(tmp_path):
    log = tmp_path / "progress.log"
    with open(log, "w") as stream:
        with StageProgress(quiet=True, stream=stream, heartbeat_s=0.1) as progress:
            progress("terrain")
            time.sleep(0.3)
    assert log.read_text() == ""
