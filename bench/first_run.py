"""What a new user sees: `make demo` in a fresh clone, cold and then warm.

    python3 bench/first_run.py [--repo .] [--target demo] [--keep DIR]

Clones the repository's HEAD into a temporary folder (no .venv, no build outputs),
runs `make TARGET` there twice and timestamps every line it prints, on stdout or
stderr, as it arrives. Reports for each run the wall time, the longest silence
between two lines (and the line that ended it) and the number of lines. The cold run
still uses this machine's pip and npm caches and its system packages, so it measures
the install steps' silences, not the network. Standard library only.
"""
from __future__ import annotations

import argparse
import json
import os
import selectors
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def timed_lines(command: list[str], cwd: Path) -> tuple[float, int, list[tuple[float, str]]]:
    """(wall s, exit status, [(seconds since start, line)]) of a command, stdout and
    stderr interleaved as they arrive."""
    start = time.monotonic()
    proc = subprocess.Popen(command, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            env=dict(os.environ, PYTHONUNBUFFERED="1"))
    sel = selectors.DefaultSelector()
    pending = {}
    for stream in (proc.stdout, proc.stderr):
        os.set_blocking(stream.fileno(), False)
        sel.register(stream, selectors.EVENT_READ)
        pending[stream] = b""
    lines: list[tuple[float, str]] = []
    open_streams = 2
    while open_streams:
        for key, _ in sel.select():
            chunk = key.fileobj.read(65536)
            now = time.monotonic() - start
            if not chunk:
                sel.unregister(key.fileobj)
                open_streams -= 1
                if pending[key.fileobj]:
                    lines.append((now, pending[key.fileobj].decode(errors="replace")))
                continue
            data = pending[key.fileobj] + chunk
            *complete, pending[key.fileobj] = data.split(b"\n")
            lines.extend((now, line.decode(errors="replace")) for line in complete)
    rc = proc.wait()
    return time.monotonic() - start, rc, lines


def silences(lines: list[tuple[float, str]], wall_s: float) -> dict:
    """The longest gap between consecutive lines (the start and the exit count as lines)."""
    stamps = [(0.0, "(start)")] + lines + [(wall_s, "(exit)")]
    gaps = [(b[0] - a[0], b[1]) for a, b in zip(stamps, stamps[1:])]
    longest = max(gaps, key=lambda g: g[0])
    return {"longest_silence_s": round(longest[0], 2), "ended_by": longest[1][:120],
            "silences_over_3s": sum(1 for g in gaps if g[0] > 3.0)}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repo", type=Path, default=Path(__file__).resolve().parents[1], help="repository to clone (its HEAD)")
    ap.add_argument("--target", default="demo", help="make target to run twice (default: demo)")
    ap.add_argument("--keep", type=Path, help="clone here and keep it (default: a temporary folder, removed)")
    args = ap.parse_args()
    work = args.keep or Path(tempfile.mkdtemp(prefix="s2s-first-run-"))
    clone = work / "clone"
    try:
        subprocess.run(["git", "clone", "--quiet", str(args.repo), str(clone)], check=True)
        results = {}
        for run in ("cold", "warm"):
            wall_s, rc, lines = timed_lines(["make", args.target], clone)
            results[run] = {"wall_s": round(wall_s, 1), "exit": rc, "lines": len(lines), **silences(lines, wall_s)}
            print(f"{run}: make {args.target} exit {rc}, {wall_s:.1f} s, {len(lines)} lines, longest silence "
                  f"{results[run]['longest_silence_s']} s (ended by: {results[run]['ended_by']!r}), "
                  f"{results[run]['silences_over_3s']} silences over 3 s", flush=True)
            if rc != 0:
                print("\n".join(line for _, line in lines[-30:]), file=sys.stderr)
                break
        print(json.dumps(results, indent=1))
        return 0 if all(r["exit"] == 0 for r in results.values()) else 1
    finally:
        if args.keep is None:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
