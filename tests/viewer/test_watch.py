"""`compile --watch`: builds, rebuilds when an input changes (saying what and when),
keeps watching after a failed rebuild, and stops cleanly on Ctrl+C."""
from __future__ import annotations

import os
import queue
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_compile_watch_rebuilds_on_change_and_survives_a_bad_edit(small_bundle, tmp_path):
    scene = tmp_path / "scene"
    shutil.copytree(small_bundle.parent / "scene", scene)
    out = tmp_path / "bundle"
    env = dict(os.environ, PYTHONFAULTHANDLER="1", PYTHONPATH=str(ROOT / "compiler") + os.pathsep + os.environ.get("PYTHONPATH", ""))
    proc = subprocess.Popen([sys.executable, "-m", "sketch2scene.cli", "compile", str(scene), "-o", str(out), "--watch",
                             "--quiet"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env,
                            # Started with SIGINT ignored, as a background job of a script is:
                            # the watch still stops on Ctrl+C.
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN))
    lines: queue.Queue[str] = queue.Queue()
    threading.Thread(target=lambda: [lines.put(line) for line in proc.stdout], daemon=True).start()
    seen: list[str] = []

    def wait_for(text: str, timeout_s: float = 240) -> None:
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            try:
                seen.append(lines.get(timeout=1))
            except queue.Empty:
                assert proc.poll() is None, "".join(seen)
                continue
            if text in seen[-1]:
                return
        raise AssertionError(f"no {text!r} in {''.join(seen)}")

    try:
        wait_for("watching")
        first = (out / "manifest.json").stat().st_ino
        good = (scene / "scene.json").read_text()
        (scene / "scene.json").write_text("{ not json")
        wait_for("build failed")
        assert (out / "manifest.json").stat().st_ino == first, "the bundle is kept"
        (scene / "scene.json").write_text(good + "\n")
        wait_for("rebuilt")
        changed = [line for line in seen if "changed:" in line]
        assert len(changed) == 2 and all(str(scene / "scene.json") in line for line in changed)
        assert (out / "manifest.json").stat().st_ino != first
    finally:
        proc.send_signal(signal.SIGINT)
        # Generous: on a loaded machine the interpreter's exit alone can take many seconds.
        try:
            rc = proc.wait(180)
        except subprocess.TimeoutExpired:
            proc.send_signal(signal.SIGABRT)  # faulthandler prints every thread's stack
            try:
                proc.wait(20)
            except subprocess.TimeoutExpired:
                proc.kill()
            time.sleep(1)
            while not lines.empty():
                seen.append(lines.get())
            raise AssertionError("the watch did not stop on Ctrl+C (SIGINT): " + "".join(seen))
    assert rc == 0, "".join(seen)
