"""`.ci/system-tools`, the script `make demo`, `make test` and `make bench` run first:
run against a PATH and a library root where the tools are absent (or faked present),
with fake `id` and `apt-get` recording what would be installed."""
from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[2] / ".ci" / "system-tools"
LIBS = ("/usr/lib/cli/nunit.framework-2.6.3/nunit.framework.dll",
        "/usr/lib/cli/Newtonsoft.Json-5.0/Newtonsoft.Json.dll", "/usr/bin/chromium",
        "/usr/lib/x86_64-linux-gnu/libusb-1.0.so.0")
TEST_PACKAGES = ["mono-mcs", "mono-runtime", "nunit-console", "libnunit-cil-dev", "libnewtonsoft-json-cil-dev",
                 "chromium"]


def _fake(bin_dir: Path, name: str, body: str) -> None:
    p = bin_dir / name
    p.write_text("#!" + shutil.which("bash") + "\n" + body + "\n")
    p.chmod(0o755)


def _run(tmp_path: Path, what: str, uid: int, present: tuple[str, ...] = (), libs: tuple[str, ...] = ()):
    """The script with only coreutils-like basics on PATH (bash, awk, printf), plus
    the tools in `present` faked; `libs` created under a fake root."""
    bin_dir, root = tmp_path / "bin", tmp_path / "root"
    bin_dir.mkdir()
    for tool in ("awk", "cat"):
        os.symlink(shutil.which(tool), bin_dir / tool)
    _fake(bin_dir, "id", f'[ "$1" = -u ] && echo {uid}')
    log = tmp_path / "apt.log"
    _fake(bin_dir, "apt-get", f'echo "$@" >> {log}')
    for tool in present:
        _fake(bin_dir, tool, "exit 0")
    for lib in libs:
        (root / lib.lstrip("/")).parent.mkdir(parents=True, exist_ok=True)
        (root / lib.lstrip("/")).write_text("")
    env = {"PATH": str(bin_dir), "S2S_SYSROOT": str(root), "HOME": str(tmp_path)}
    proc = subprocess.run([shutil.which("bash"), str(SCRIPT), what], capture_output=True, text=True, env=env, timeout=60)
    calls = log.read_text().splitlines() if log.exists() else []
    return proc, calls


def test_root_installs_every_missing_tool(tmp_path):
    proc, calls = _run(tmp_path, "test", uid=0)
    assert proc.returncode == 0, proc.stderr
    assert calls[0] == "update -qq"
    installed = calls[1].split()
    assert installed[:3] == ["install", "-y", "-qq"]
    assert set(installed[3:]) == {"python3-venv", "nodejs", "npm", *TEST_PACKAGES}
    assert len(installed[3:]) == len(set(installed[3:]))  # no package named twice
    assert "chromium" in proc.stderr  # says what it installs


def test_not_root_stops_with_the_one_command(tmp_path):
    proc, calls = _run(tmp_path, "test", uid=1000, present=("python3", "node", "npm"))
    assert proc.returncode == 1
    assert calls == []  # nothing attempted
    assert "S2S-E150" in proc.stderr
    command = [line for line in proc.stderr.splitlines() if "apt-get install" in line]
    assert len(command) == 1
    assert set(command[0].split("apt-get install -y", 1)[1].split()) == set(TEST_PACKAGES)


def test_nothing_to_do_when_everything_is_there(tmp_path):
    tools = ("python3", "node", "npm", "mcs", "mono", "nunit-console")
    proc, calls = _run(tmp_path, "bench", uid=1000, present=tools, libs=LIBS)
    assert (proc.returncode, calls, proc.stderr) == (0, [], "")


@pytest.mark.parametrize("what, extra", [("demo", set()), ("bench", {"libusb-1.0-0"})])
def test_each_target_asks_for_its_own_tools(tmp_path, what, extra):
    proc, calls = _run(tmp_path, what, uid=0, present=("python3", "node", "npm"))
    assert proc.returncode == 0, proc.stderr
    expected = set() if what == "demo" else set(TEST_PACKAGES) | extra
    assert (set(calls[1].split()[3:]) if calls else set()) == expected
    assert calls == [] if what == "demo" else len(calls) == 2


def test_unknown_target_is_a_usage_error(tmp_path):
    proc, _ = _run(tmp_path, "deploy", uid=0)
    assert proc.returncode == 2
