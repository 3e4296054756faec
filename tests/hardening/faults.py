"""Shared helpers of the fault suite: run the CLI in-process, snapshot folders, and
mount a tiny tmpfs (a real full or read-only disk) where the system allows it."""
from __future__ import annotations

import contextlib
import hashlib
import os
import subprocess
from pathlib import Path

import pytest

from sketch2scene.cli import main


def snapshot(root: Path) -> dict[str, str]:
    """Every entry under `root` (not following links) -> its kind and content hash;
    iterative, so a 1,100-level folder costs no recursion."""
    out: dict[str, str] = {}
    root = Path(root)
    if not os.path.lexists(root):
        return out
    stack = [(str(root), "")]
    while stack:
        here, prefix = stack.pop()
        with os.scandir(here) as it:
            for e in it:
                rel = prefix + e.name
                if e.is_symlink():
                    out[rel] = "link:" + os.readlink(e.path)
                elif e.is_dir(follow_symlinks=False):
                    out[rel] = "dir"
                    stack.append((e.path, rel + "/"))
                elif e.is_file(follow_symlinks=False):
                    with open(e.path, "rb") as fh:
                        out[rel] = hashlib.sha256(fh.read()).hexdigest()
                else:
                    out[rel] = "special"
    return out


def remove_tree(root: Path) -> None:
    """Remove `root` however deep it is (shutil.rmtree recurses: a 1,100-level folder
    left behind would break pytest's own cleanup of old temporary folders)."""
    subprocess.run(["rm", "-rf", "--", str(root)], check=False)


def run_cli(argv: list[str], capsys, *, rc: int, code: str | None = None) -> str:
    """Run the CLI in this process; assert the exit code, the error code in stderr,
    one line per problem and no traceback (an escaping exception fails the test)."""
    capsys.readouterr()
    got = main([str(a) for a in argv])
    captured = capsys.readouterr()
    err = captured.err
    assert got == rc, f"exit {got} != {rc}: {err[-2000:]}"
    assert "Traceback" not in err and "Traceback" not in captured.out
    if code is not None:
        assert code in err, f"{code} not in: {err[-2000:]}"
    return err


@contextlib.contextmanager
def tiny_tmpfs(where: Path, size: str = "1m", *, read_only: bool = False):
    """A real tmpfs of `size` at `where` (root only); skips, saying why, where mounting
    is not allowed (the monkeypatched cases cover those machines)."""
    where.mkdir(parents=True, exist_ok=True)
    opts = f"size={size}" + (",ro" if read_only else "")
    res = subprocess.run(["mount", "-t", "tmpfs", "-o", opts, "tmpfs", str(where)], capture_output=True, text=True)
    if res.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {res.stderr.strip()[:200]}")
    try:
        yield where
    finally:
        subprocess.run(["umount", "-l", str(where)], check=False)
