"""Sketches drawn by code, as a user would: strokes in the paper's colors on white,
optionally rough (wobbly edges, color drift, anti-aliasing, pencil outlines).
Fixtures for tests and the shipped example; all randomness from the seed."""
from __future__ import annotations

import math

import numpy as np
from PIL import Image, ImageDraw, ImageFilter

from ..defaults import SKETCH_DEFAULT_LEGEND

KINDS = ("river_village", "lake_town", "houses_only", "crossroads")


def _jitter(rng, color, rough: bool):
    if not rough:
        return tuple(color)
    shift = int(rng.integers(-25, 26))  # lighter or darker, and a little off-hue
    return tuple(int(np.clip(c + shift + rng.integers(-10, 11), 0, 255)) for c in color)


def _wobble(pts, rng, amount: float):
    pts = np.asarray(pts, dtype=np.float64)
    return [tuple(p) for p in pts + rng.normal(0, amount, pts.shape)]


def draw_sketch(kind: str = "river_village", size_px: int = 512, seed: int = 0, rough: bool = False) -> np.ndarray:
    """A sketch drawn in image space in the default legend's colors (for the iso view the picture is
    the camera's view; strokes are simply where things should appear).

    Parameters
    ----------
    kind : str
        One of KINDS (ValueError otherwise).
    size_px : int
        The picture's side S, pixels.
    seed : int
        Draws the layout's small shifts (and the rough style's wobble and color jitter).
    rough : bool
        Hand-drawn: wobbly strokes, jittered colors, pencil outlines.

    Returns
    -------
    (S, S, 3) uint8
        sRGB on white, row 0 = top.
    """
    if kind not in KINDS:
        raise ValueError(f"unknown sketch kind {kind!r}; one of {KINDS}")
    rng = np.random.default_rng(seed)
    s = size_px
    img = Image.new("RGB", (s, s), (255, 255, 255))
    d = ImageDraw.Draw(img)
    col = {k: v for k, v in SKETCH_DEFAULT_LEGEND.items()}
    wob = 0.006 * s if rough else 0.0

    def poly(points, color):
        pts = _wobble(np.asarray(points) * s, rng, wob)
        d.polygon(pts, fill=_jitter(rng, color, rough))
        if rough:
            d.line(pts + [pts[0]], fill=(30, 30, 30), width=max(1, s // 256))

    def stroke(points, color, width):
        pts = _wobble(np.asarray(points) * s, rng, wob)
        d.line(pts, fill=_jitter(rng, color, rough), width=int(width * s), joint="curve")
        r = width * s / 2
        for x, y in (pts[0], pts[-1]):
            d.ellipse([x - r, y - r, x + r, y + r], fill=_jitter(rng, color, rough))

    def house(cx, cy, w, h, color=col["building"]):
        poly([(cx - w / 2, cy - h / 2), (cx + w / 2, cy - h / 2), (cx + w / 2, cy + h / 2), (cx - w / 2, cy + h / 2)], color)

    def blob(cx, cy, rx, ry, color, n=24):
        t = np.linspace(0, 2 * math.pi, n, endpoint=False)
        r = 1.0 + 0.12 * np.sin(3 * t + rng.uniform(0, 6)) + (0.05 * rng.standard_normal(n) if rough else 0)
        poly(np.stack([cx + rx * r * np.cos(t), cy + ry * r * np.sin(t)], -1), color)

    phase = rng.uniform(-0.05, 0.05)
    if kind == "river_village":
        x = np.linspace(-0.05, 1.05, 40)
        river = np.stack([x, 0.32 + phase + 0.08 * np.sin(x * 5.0 + rng.uniform(0, 1))], -1)
        stroke(river, col["water"], 0.07)
        road = np.stack([np.full(20, 0.55 + phase), np.linspace(0.1, 0.95, 20)], -1)
        stroke(road, col["road"], 0.035)
        for k in range(6):
            house(0.66 + 0.12 * (k % 2) + phase, 0.5 + 0.1 * (k // 2), 0.06, 0.045)
        blob(0.22, 0.7, 0.12, 0.09, col["tree"])
    elif kind == "lake_town":
        blob(0.3 + phase, 0.45, 0.16, 0.12, col["water"])
        stroke([(0.05, 0.8), (0.5, 0.75), (0.95, 0.7)], col["road"], 0.035)
        stroke([(0.6, 0.75), (0.62, 0.2)], col["road"], 0.03)
        house(0.75, 0.35, 0.1, 0.07)  # a large block: split into lots
        house(0.72, 0.55, 0.05, 0.04)
        house(0.45, 0.88, 0.06, 0.05)
        blob(0.82, 0.88, 0.08, 0.06, col["tree"])
        blob(0.15, 0.15, 0.1, 0.06, col["tree"])
    elif kind == "houses_only":
        for k in range(5):
            house(0.25 + 0.13 * k + phase, 0.4 + 0.15 * math.sin(k * 1.7), 0.06, 0.05)
    elif kind == "crossroads":
        x = np.linspace(-0.05, 1.05, 30)
        stroke(np.stack([0.6 + 0.04 * np.sin(x * 4 + 1) + phase, x], -1), col["water"], 0.06)
        stroke([(0.05, 0.5), (0.95, 0.52)], col["road"], 0.035)
        blob(0.8, 0.3, 0.1, 0.08, col["tree"])
        house(0.3, 0.35, 0.06, 0.05)
        house(0.3, 0.68, 0.07, 0.05)
    if rough:
        img = img.filter(ImageFilter.GaussianBlur(0.8))  # anti-aliased, scanned look
    return np.asarray(img)


def save_sketch(path, kind: str = "river_village", size_px: int = 512, seed: int = 0, rough: bool = False) -> None:
    """Write draw_sketch(kind, size_px, seed, rough) as a PNG (or the format path's suffix names)."""
    Image.fromarray(draw_sketch(kind, size_px, seed, rough)).save(path)


EXAMPLES = {  # file name -> (kind, size, seed, rough): the sketches shipped in examples/sketches/
    "river-village.png": ("river_village", 512, 1, True),
    "lake-town.png": ("lake_town", 512, 0, False),
    "houses-only.png": ("houses_only", 512, 0, True),
    "crossroads.png": ("crossroads", 512, 2, True),
}


def main(argv=None) -> int:
    """python -m sketch2scene.synth.sketches FOLDER: (re)draw the shipped example sketches."""
    import sys
    from pathlib import Path

    args = sys.argv[1:] if argv is None else argv
    folder = Path(args[0] if args else "examples/sketches")
    folder.mkdir(parents=True, exist_ok=True)
    for name, (kind, size, seed, rough) in EXAMPLES.items():
        save_sketch(folder / name, kind, size, seed, rough)
        print(f"wrote {folder / name}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
