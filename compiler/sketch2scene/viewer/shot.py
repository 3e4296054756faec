"""A headless Chromium (Debian's `chromium`) rendering the viewer page once: the page
posts its canvas as PNG and every console error to the server, then says done."""
from __future__ import annotations

import base64
import os
import shutil
import signal
import subprocess
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import urlencode

from ..errors import fail
from .server import ViewerServer

CHROMIUM_HINT = "apt-get install -y chromium (make test installs it)"


def find_chromium() -> str:
    """The headless Chromium to run ($S2S_CHROMIUM first); S2S-E151 when there is none."""
    for name in (os.environ.get("S2S_CHROMIUM"), "chromium", "chromium-browser", "/usr/bin/chromium"):
        if name and (shutil.which(name) or (Path(name).is_file() and os.access(name, os.X_OK))):
            return shutil.which(name) or name
    raise fail("S2S-E151", f"headless Chromium is not installed: {CHROMIUM_HINT}")


def _stop(proc: subprocess.Popen) -> None:
    """Chromium and the helper processes it started (its own process group)."""
    for sig, wait_s in ((signal.SIGTERM, 10), (signal.SIGKILL, 10)):
        try:
            os.killpg(proc.pid, sig)
        except ProcessLookupError:
            return
        try:
            proc.wait(wait_s)
        except subprocess.TimeoutExpired:
            continue
        time.sleep(0.2)  # its helpers leave with it
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        return


@dataclass
class Shot:
    """The pictures the page took (PNG bytes: the first with every layer the caller
    asked for, then one after each toggle) and the console errors it reported."""

    pngs: list[bytes] = field(default_factory=list)
    errors: list[str] = field(default_factory=list)
    info: dict = field(default_factory=dict)


def screenshot(bundle: Path, size_px: tuple[int, int] = (1280, 800), hide: tuple[str, ...] = (),
               toggle: tuple[str, ...] = (), timeout_s: float = 180.0, live: bool = False) -> Shot:
    """Render the viewer page for `bundle` in headless Chromium (software WebGL).

    hide: layers switched off before the first picture; toggle: layers whose check
    box is clicked after it, one more picture after each click; live: the page also
    listens for rebuilds, as it does when viewed."""
    chromium = find_chromium()
    shot = Shot()
    with ViewerServer(bundle) as server, \
            tempfile.TemporaryDirectory(prefix="s2s-chromium-", ignore_cleanup_errors=True) as profile:
        query = {"shot": "1", "w": str(size_px[0]), "h": str(size_px[1]), "hide": ",".join(hide), "toggle": ",".join(toggle),
                 "live": "1" if live else "0"}
        url = server.url + "?" + urlencode(query)
        cmd = [chromium, "--headless=new", "--no-sandbox", "--disable-gpu-sandbox", "--use-angle=swiftshader",
               "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist", "--no-first-run", "--no-default-browser-check",
               "--disable-extensions", "--disable-background-networking", "--disable-component-update",
               "--disable-sync", "--mute-audio", "--disable-dev-shm-usage", f"--user-data-dir={profile}",
               f"--window-size={size_px[0] + 320},{size_px[1] + 200}", "--enable-logging=stderr", "--v=0", url]
        log = Path(profile) / "chromium.log"
        with open(log, "wb") as err:
            proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=err, start_new_session=True)
            try:
                reports = server.wait_report("done", timeout_s)
            finally:
                _stop(proc)
        chromium_log = log.read_text("utf-8", "replace")
    for r in reports:
        if r.get("kind") == "shot":
            shot.pngs.append(base64.b64decode(r["png"].split(",", 1)[1]))
        elif r.get("kind") == "error":
            shot.errors.append(str(r.get("message")))
        elif r.get("kind") == "done":
            shot.info = r.get("info", {})
    # Console errors Chromium logged that the page's own hooks could not see (a module
    # that failed to load before the hooks ran).
    shot.errors += [line for line in chromium_log.splitlines() if ":CONSOLE" in line and "ERROR" in line.upper()[:80]]
    if not any(r.get("kind") == "done" for r in reports):
        shot.errors.append(f"the page did not finish within {timeout_s:g} s; chromium log tail: {chromium_log[-1500:]}")
    return shot
