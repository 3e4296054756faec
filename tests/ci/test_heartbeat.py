"""`.ci/heartbeat`, which `make` runs around its long silent install steps: the
command's output and exit status pass through, and a silent stretch gets lines."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[2] / ".ci" / "heartbeat"


def _run(*command: str, interval_s: float = 0.2) -> subprocess.CompletedProcess:
    env = dict(os.environ, S2S_HEARTBEAT_S=str(interval_s))
    return subprocess.run([sys.executable, str(SCRIPT), "unpacking", "--", *command],
                          capture_output=True, env=env, timeout=60)


def test_silent_stretch_gets_heartbeat_lines_and_status_passes_through():
    r = _run(sys.executable, "-c", "import sys, time; print('first', flush=True); time.sleep(1.0); "
             "print('last', flush=True); sys.exit(7)")
    assert r.returncode == 7
    assert r.stdout.decode().split() == ["first", "last"]
    beats = [line for line in r.stderr.decode().splitlines() if line.startswith("  ... unpacking, ")]
    assert len(beats) >= 3, r.stderr


def test_chatty_command_gets_no_heartbeat():
    r = _run(sys.executable, "-c", "import time\nfor i in range(10):\n    print(i, flush=True); time.sleep(0.05)",
             interval_s=1.0)
    assert r.returncode == 0
    assert r.stdout.decode().split() == [str(i) for i in range(10)]
    assert "..." not in r.stderr.decode()


def test_stderr_passes_through_and_usage_error():
    r = _run(sys.executable, "-c", "import sys; sys.stderr.write('warn\\n')")
    assert r.returncode == 0 and "warn" in r.stderr.decode()
    bad = subprocess.run([sys.executable, str(SCRIPT), "label", "no-separator"], capture_output=True)
    assert bad.returncode == 2 and b"usage" in bad.stderr
