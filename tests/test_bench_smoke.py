"""The seconds-long smoke run of `make bench` (the full run is never part of make test)."""
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_bench_smoke_runs(tmp_path):
    before = sorted((ROOT / "bench" / "results").iterdir()), (ROOT / "docs" / "benchmarks.md").stat().st_mtime_ns
    proc = subprocess.run([sys.executable, str(ROOT / "bench" / "run.py"), "--smoke", "--out", str(tmp_path)],
                          capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "256 px  compile" in proc.stdout
    assert "| 256 | **ours** (cold" in proc.stdout  # our heightmap measured in the baselines' harness
    assert "interleaved | 256 | " in proc.stdout  # the floor-target stages timed back to back with their floors
    assert "memory rate | 256 | " in proc.stdout  # and against the bytes at the memory's streaming rate
    assert "splat blend | 256 | " in proc.stdout  # and the splat's blur alone against its memory floor
    assert "objects | 256 | " in proc.stdout  # footprint, position, height, yaw and tree accuracy of the same compile
    # Every row comes after its table's header.
    assert "| image px | method | seconds |" in proc.stdout and "objects | image px | buildings |" in proc.stdout
    assert proc.stdout.index("| image px | method") < proc.stdout.index("| 256 | **ours**")
    # Scratch goes where --out says; nothing in the source tree changes.
    assert (tmp_path / "scene-256" / "scene.json").is_file()
    assert (sorted((ROOT / "bench" / "results").iterdir()), (ROOT / "docs" / "benchmarks.md").stat().st_mtime_ns) == before
