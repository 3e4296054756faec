"""The 3D viewer in headless Chromium (Debian's `chromium`, software WebGL): the page
loads the bundle with no console error, its picture shows the terrain in the splat's
colours (checked against the compiler's own splat preview), and a layer toggle
changes the picture. The server serves only the bundle's files and announces a
rebuilt bundle."""
from __future__ import annotations

import io
import json
import shutil
import threading
import time
import urllib.error
import urllib.request
from pathlib import Path

import numpy as np
from PIL import Image

from sketch2scene.cli import main
from sketch2scene.viewer import ViewerServer, screenshot


def _rgb(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(np.float64)


def _chroma(rgb: np.ndarray) -> np.ndarray:
    """Median chromaticity (r, g) / (r + g + b) of (N, 3) colours: free of the shading."""
    s = rgb.sum(axis=1, keepdims=True) + 1e-6
    return np.median(rgb[:, :2] / s, axis=0)


def test_page_shows_the_terrain_in_its_splat_colours_and_toggles_change_it(small_bundle):
    shot = screenshot(small_bundle, size_px=(640, 400), hide=("prefabs", "trees"), toggle=("splat", "water"), live=True)
    assert shot.errors == []
    assert len(shot.pngs) == 3 and set(shot.info["layers"]) >= {"terrain", "splat", "water", "prefabs", "trees"}
    first, no_splat, no_water = map(_rgb, shot.pngs)
    assert first.shape == (400, 640, 3)
    background = first[0, 0]
    terrain = np.abs(first - background).sum(axis=-1) > 30
    assert 0.15 < terrain.mean() < 0.98, "the terrain fills part of the picture, not none or all"
    assert first[terrain].std(axis=0).max() > 8, "not one flat colour"
    magenta = (first[..., 0] > 200) & (first[..., 1] < 60) & (first[..., 2] > 200)
    assert magenta.mean() < 1e-3, "no missing-texture magenta"
    # The splat preview is the compiler's map of the same weights in the layers' colours.
    preview = np.asarray(Image.open(small_bundle / "previews" / "splat.png").convert("RGB")).astype(np.float64)
    preview = preview[: preview.shape[1]]  # the map, without its legend strip below
    want = _chroma(preview.reshape(-1, 3))
    got = _chroma(first[terrain])
    assert np.abs(got - want).max() < 0.04, (got, want)
    # Splat off: the same terrain in gray; water off: the picture changes again.
    gray = _chroma(no_splat[terrain])
    assert np.abs(gray - 1 / 3).max() < 0.03 and np.abs(gray - want).max() > 0.04
    assert np.abs(no_water - no_splat).sum(axis=-1).__gt__(30).mean() > 0.002


def test_a_broken_bundle_is_reported_not_shown(small_bundle, tmp_path, capsys):
    broken = tmp_path / "broken"
    shutil.copytree(small_bundle, broken)
    heightmap = broken / json.loads((broken / "manifest.json").read_text())["terrain"]["heightmap"]["path"]
    heightmap.write_bytes(heightmap.read_bytes()[:100])
    out = tmp_path / "shot.png"
    assert main(["view", str(broken), "--screenshot", str(out)]) == 1
    err = capsys.readouterr().err
    assert "S2S-E152" in err and "heightmap" in err
    assert not out.exists()


def test_cli_screenshot_writes_a_png(small_bundle, tmp_path, capsys):
    out = tmp_path / "shot.png"
    assert main(["view", str(small_bundle), "--screenshot", str(out), "--size", "320", "200"]) == 0
    assert Image.open(out).size == (320, 200)
    assert "wrote" in capsys.readouterr().out


def _get(url: str) -> tuple[int, bytes]:
    try:
        with urllib.request.urlopen(url, timeout=10) as r:
            return r.status, r.read()
    except urllib.error.HTTPError as e:
        return e.code, b""


def test_server_serves_the_page_three_and_only_the_bundle(small_bundle, tmp_path):
    (small_bundle.parent / "secret.txt").write_text("not yours")
    with ViewerServer(small_bundle) as server:
        assert _get(server.url)[0] == 200
        status, js = _get(server.url + "three/build/three.module.js")
        assert status == 200 and b"three.js authors" in js[:400].lower()
        assert _get(server.url + "bundle/manifest.json") == (200, (small_bundle / "manifest.json").read_bytes())
        for bad in ("bundle/../secret.txt", "bundle/%2e%2e/secret.txt", "bundle//etc/passwd", "static/../server.py"):
            assert _get(server.url + bad)[0] == 404, bad


def test_server_announces_a_rebuilt_bundle(small_bundle, tmp_path):
    bundle = tmp_path / "b"
    shutil.copytree(small_bundle, bundle)
    with ViewerServer(bundle) as server:
        lines = []

        def listen():
            with urllib.request.urlopen(server.url + "events", timeout=20) as r:
                for raw in r:
                    lines.append(raw.decode().strip())
                    if lines[-1] == "data: reload":
                        return

        t = threading.Thread(target=listen, daemon=True)
        t.start()
        while not lines:
            time.sleep(0.05)
        manifest = bundle / "manifest.json"
        text = manifest.read_text()
        manifest.unlink()
        manifest.write_text(text)  # a new file, as the atomic writer's swap gives
        t.join(20)
        assert "data: reload" in lines
