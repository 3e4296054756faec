"""Messy sketches with truth: the same kind of layout (a river, a road crossing it on
a bridge, houses, a wood) drawn the way people really draw it: MS Paint strokes,
tablet hatching saved as JPEG, light markers on a small JPEG, a phone photo of gray
paper under uneven light, hollow building outlines, pencil outlines around fills,
crayon, watercolor bleed, grid and lined paper, a legend box, handwritten labels.

The truth is the layout's clean shapes rasterized before any style touches them
(nothing here knows how sketches are read): per category a bool (H, W) mask, the
building rectangles and the number of bridges. Everything random comes from the seed.
"""
from __future__ import annotations

import io
import math
from dataclasses import dataclass, field

import numpy as np
from PIL import Image, ImageDraw, ImageFilter, ImageFont
from scipy import ndimage

from ..world.model import CLASSES, World
from ..world.render import camera_vectors

CATEGORIES = ("water", "road", "bridge", "building", "tree")

# style -> what it changes. Sizes are (width, height) px.
STYLES: dict[str, dict] = {
    "paint": dict(palette="paint", fill="brush", antialias=False),
    "tablet_hatch": dict(palette="paper", fill="hatch", jpeg=80),
    "light_marker": dict(palette="light", fill="marker", size=(640, 480), jpeg=60),
    "phone_photo": dict(palette="ink", fill="marker", paper=(176, 172, 164), photo=True, jpeg=85),
    "photo_on_desk": dict(palette="ink", fill="marker", paper=(235, 232, 225), photo=True, desk=True, jpeg=85),
    "hollow_outlines": dict(palette="paper", fill="flat", hollow_buildings=True),
    "pencil_outlines": dict(palette="marker", fill="marker", pencil=True),
    "small_256": dict(palette="paper", fill="flat", size=(256, 256), wobble=1.5),
    "large_2048": dict(palette="marker", fill="marker", size=(2048, 2048), jpeg=90),
    "crayon": dict(palette="crayon", fill="crayon"),
    "watercolor": dict(palette="watercolor", fill="watercolor"),
    "grid_paper": dict(palette="marker", fill="marker", grid=True),
    "lined_paper": dict(palette="marker", fill="marker", lined=True),
    "legend_box": dict(palette="paper", fill="flat", legend_box=True),
    "handwritten_text": dict(palette="paper", fill="flat", text=True, jpeg=90),
    "purple_pond": dict(palette="paper", fill="flat", water_color=(128, 64, 160)),
}

PALETTES = {  # category -> sRGB
    "paper": {"water": (40, 100, 220), "road": (128, 128, 128), "bridge": (240, 130, 30), "building": (245, 205, 40),
              "tree": (40, 160, 60)},
    "paint": {"water": (63, 72, 204), "road": (127, 127, 127), "bridge": (255, 127, 39), "building": (255, 242, 0),
              "tree": (34, 177, 76)},
    "light": {"water": (111, 168, 220), "road": (160, 160, 160), "bridge": (246, 178, 107), "building": (255, 217, 102),
              "tree": (147, 196, 125)},
    "ink": {"water": (35, 85, 175), "road": (105, 105, 108), "bridge": (215, 105, 35), "building": (230, 185, 35),
            "tree": (30, 90, 50)},
    "marker": {"water": (50, 120, 215), "road": (135, 135, 140), "bridge": (235, 120, 40), "building": (250, 200, 50),
               "tree": (60, 150, 70)},
    "crayon": {"water": (40, 90, 205), "road": (115, 115, 118), "bridge": (240, 125, 30), "building": (250, 210, 40),
               "tree": (40, 145, 55)},
    "watercolor": {"water": (60, 115, 205), "road": (118, 120, 128), "bridge": (230, 125, 50), "building": (240, 195, 60),
                   "tree": (70, 150, 70)},
}


@dataclass
class MessySketch:
    """A drawn sketch and what it means. rgb: uint8 (H, W, 3); masks: category ->
    bool (H, W) (water continues under the bridge; road includes the crossing);
    buildings: pixel rectangles (x0, y0, x1, y1); jpeg: the encoded file when the
    style saves as JPEG (bytes), else None (save rgb as PNG)."""

    style: str
    rgb: np.ndarray
    masks: dict[str, np.ndarray]
    buildings: list[tuple[float, float, float, float]]
    bridges: int
    jpeg: bytes | None = None
    notes: dict = field(default_factory=dict)

    def resized(self, shape: tuple[int, int]) -> "MessySketch":
        """The truth of the same drawing read at (height, width) px: masks resized
        (nearest), building rectangles scaled; no picture."""
        h0, w0 = self.masks["water"].shape
        h, w = shape
        masks = {k: np.asarray(Image.fromarray(m).resize((w, h), Image.Resampling.NEAREST)) for k, m in self.masks.items()}
        sx, sy = w / w0, h / h0
        boxes = [(x0 * sx, y0 * sy, x1 * sx, y1 * sy) for x0, y0, x1, y1 in self.buildings]
        return MessySketch(self.style, np.zeros((h, w, 3), np.uint8), masks, boxes, self.bridges, None, dict(self.notes))

    def stacked(self, categories=CATEGORIES) -> np.ndarray:
        """The truth masks in the order of categories: a perfect reading.

        Parameters
        ----------
        categories : sequence of str
            Keys of `masks`.

        Returns
        -------
        (C, H, W) bool
            One channel per category, row 0 = top of the picture.
        """
        return np.stack([self.masks[c] for c in categories])

    def save(self, path) -> str:
        """Write the sketch as its style stores it; returns the path written (.jpg or .png)."""
        from pathlib import Path

        path = Path(path)
        if self.jpeg is not None:
            path = path.with_suffix(".jpg")
            path.write_bytes(self.jpeg)
        else:
            path = path.with_suffix(".png")
            Image.fromarray(self.rgb).save(path)
        return str(path)


@dataclass
class _Shape:
    category: str
    kind: str  # "poly" or "line"
    pts: np.ndarray  # (N, 2) unit coordinates, x right, y down
    width: float = 0.0  # line width, unit of the picture's width


def _layout(rng: np.random.Generator) -> tuple[list[_Shape], list[np.ndarray]]:
    """Shapes of one scene and the building quads (unit coordinates). The lower right
    corner stays free (room for a legend box or a label)."""
    shapes: list[_Shape] = []
    x = np.linspace(-0.05, 1.05, 48)
    y_r = rng.uniform(0.28, 0.4)
    river = np.stack([x, y_r + rng.uniform(0.04, 0.08) * np.sin(x * rng.uniform(4, 6) + rng.uniform(0, 6))], -1)
    river_w = rng.uniform(0.06, 0.08)
    shapes.append(_Shape("water", "line", river, river_w))
    x_road = rng.uniform(0.42, 0.58)
    yy = np.linspace(0.04, 0.96, 24)
    road = np.stack([x_road + 0.03 * np.sin(yy * 3 + rng.uniform(0, 6)), yy], -1)
    road_w = rng.uniform(0.03, 0.04)
    shapes.append(_Shape("road", "line", road, road_w))
    # The bridge: a deck drawn where the road crosses the river.
    k = int(np.argmin(np.abs(yy - np.interp(road[:, 0].mean(), river[:, 0], river[:, 1]))))
    yc = float(np.interp(road[k, 0], river[:, 0], river[:, 1]))
    xc = float(np.interp(yc, road[:, 1], road[:, 0]))
    half_l, half_w = river_w * 0.95, road_w * 0.75
    shapes.append(_Shape("bridge", "poly", np.array([(xc - half_w, yc - half_l), (xc + half_w, yc - half_l),
                                                     (xc + half_w, yc + half_l), (xc - half_w, yc + half_l)])))
    # A wood left of the road, north or south of the river.
    t = np.linspace(0, 2 * math.pi, 28, endpoint=False)
    cx, cy = rng.uniform(0.15, 0.28), rng.uniform(0.62, 0.75)
    rx, ry = rng.uniform(0.09, 0.13), rng.uniform(0.07, 0.1)
    r = 1.0 + 0.1 * np.sin(3 * t + rng.uniform(0, 6)) + 0.04 * rng.standard_normal(len(t))
    shapes.append(_Shape("tree", "poly", np.stack([cx + rx * r * np.cos(t), cy + ry * r * np.sin(t)], -1)))
    # Six houses right of the road, clear of the river, the road and each other.
    houses: list[np.ndarray] = []
    tries = 0
    while len(houses) < 6 and tries < 500:
        tries += 1
        w, h = rng.uniform(0.05, 0.07), rng.uniform(0.04, 0.055)
        hx, hy = rng.uniform(x_road + 0.09, 0.93), rng.uniform(0.5, 0.9)
        if hx > 0.68 and hy > 0.74:
            continue  # the free corner
        ang = rng.uniform(-0.2, 0.2)
        ca, sa = math.cos(ang), math.sin(ang)
        quad = np.array([(hx + ca * dx - sa * dy, hy + sa * dx + ca * dy)
                         for dx, dy in ((-w / 2, -h / 2), (w / 2, -h / 2), (w / 2, h / 2), (-w / 2, h / 2))])
        if abs(hy - float(np.interp(hx, river[:, 0], river[:, 1]))) < river_w / 2 + h + 0.03:
            continue
        if any(np.hypot(*(q.mean(0) - quad.mean(0))) < 0.1 for q in houses):
            continue
        houses.append(quad)
    for q in houses:
        shapes.append(_Shape("building", "poly", q))
    return shapes, houses


def _scaled(pts: np.ndarray, size: tuple[int, int]) -> list[tuple[float, float]]:
    w, h = size
    return [(float(p[0] * w), float(p[1] * h)) for p in pts]


def _shape_mask(shape: _Shape, size: tuple[int, int], ss: int = 1, wobble_px: float = 0.0,
                rng: np.random.Generator | None = None, outline_px: float = 0.0) -> np.ndarray:
    """float32 (H, W) coverage of a shape, anti-aliased by supersampling ss x ss."""
    w, h = size
    im = Image.new("L", (w * ss, h * ss), 0)
    d = ImageDraw.Draw(im)
    pts = np.asarray(_scaled(shape.pts, size))
    if wobble_px > 0 and rng is not None:
        n = len(pts)
        noise = ndimage.gaussian_filter1d(rng.normal(0, wobble_px * 2.0, (n, 2)), 1.5, axis=0, mode="wrap")
        pts = pts + noise
    pts = [(float(x * ss), float(y * ss)) for x, y in pts]
    if shape.kind == "line":
        lw = max(1.0, shape.width * w * ss)
        d.line(pts, fill=255, width=int(round(lw)), joint="curve")
        for x, y in (pts[0], pts[-1]):
            d.ellipse([x - lw / 2, y - lw / 2, x + lw / 2, y + lw / 2], fill=255)
    elif outline_px > 0:
        d.line(pts + [pts[0], pts[1]], fill=255, width=max(1, int(round(outline_px * ss))), joint="curve")
    else:
        d.polygon(pts, fill=255)
    m = np.asarray(im, np.float32) / 255.0
    if ss > 1:
        m = m.reshape(h, ss, w, ss).mean(axis=(1, 3))
    return m


def _truth(shapes: list[_Shape], size: tuple[int, int]) -> dict[str, np.ndarray]:
    w, h = size
    out = {c: np.zeros((h, w), bool) for c in CATEGORIES}
    for s in shapes:
        out[s.category] |= _shape_mask(s, size) >= 0.5
    return out


def _smooth_noise(rng, shape, sigma: float) -> np.ndarray:
    n = ndimage.gaussian_filter(rng.standard_normal(shape), sigma, mode="wrap")
    return n / max(float(n.std()), 1e-9)


def _stripes(size, angle: float, period: float, duty: float, rng, jitter: float = 0.0) -> np.ndarray:
    w, h = size
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    u = xx * math.cos(angle) + yy * math.sin(angle)
    if jitter > 0:
        u = u + jitter * period * _smooth_noise(rng, (h, w), period * 2)
    return ((u % period) < duty * period).astype(np.float32)


def _apply_ink(canvas: np.ndarray, cover: np.ndarray, color, mode: str, alpha: float = 1.0) -> None:
    """canvas float (H, W, 3) 0..1 in place; cover float (H, W) 0..1."""
    c = np.asarray(color, np.float32) / 255.0
    a = np.clip(cover * alpha, 0, 1)[..., None]
    if mode == "multiply":  # transparent ink: paper and earlier ink show through
        canvas *= 1.0 - a * (1.0 - c)
    else:  # opaque paint
        canvas *= 1.0 - a
        canvas += a * c


def _jitter(rng, color, amount: int) -> tuple[int, int, int]:
    shift = int(rng.integers(-amount, amount + 1))
    return tuple(int(np.clip(v + shift + rng.integers(-amount // 2, amount // 2 + 1), 0, 255)) for v in color)


def _font(px: int):
    try:
        return ImageFont.load_default(size=max(8, px))
    except TypeError:  # Pillow without scalable default font
        return ImageFont.load_default()


def _draw_text_mask(size, text: str, xy, px: int, angle: float, stroke: int) -> np.ndarray:
    w, h = size
    im = Image.new("L", (w, h), 0)
    d = ImageDraw.Draw(im)
    d.text(xy, text, fill=255, font=_font(px), stroke_width=stroke, stroke_fill=255)
    im = im.rotate(math.degrees(angle), center=xy, resample=Image.Resampling.BILINEAR)
    return np.asarray(im, np.float32) / 255.0


def draw_messy(style: str, seed: int = 0, size: tuple[int, int] | None = None) -> MessySketch:
    """One messy sketch of the given style (see STYLES) with its truth."""
    if style not in STYLES:
        raise ValueError(f"unknown messy style {style!r}; one of {tuple(STYLES)}")
    spec = dict(STYLES[style])
    rng = np.random.default_rng([seed, list(STYLES).index(style)])
    w, h = size or spec.get("size", (512, 512))
    shapes, houses = _layout(rng)
    truth = _truth(shapes, (w, h))
    palette = dict(PALETTES[spec["palette"]])
    if "water_color" in spec:
        palette["water"] = spec["water_color"]
    scale = w / 512.0
    paper = np.asarray(spec.get("paper", (252, 251, 248)), np.float32) / 255.0
    canvas = np.ones((h, w, 3), np.float32) * paper
    # Paper rulings first: the drawing goes over them.
    if spec.get("grid"):
        step = max(6, int(round(rng.uniform(0.035, 0.045) * w)))
        lines = np.zeros((h, w), np.float32)
        lines[:, ::step] = 1.0
        lines[::step, :] = 1.0
        _apply_ink(canvas, ndimage.gaussian_filter(lines, 0.5) * 1.6, (150, 190, 225), "multiply", 0.8)
    if spec.get("lined"):
        step = max(8, int(round(rng.uniform(0.05, 0.06) * h)))
        lines = np.zeros((h, w), np.float32)
        lines[step // 2::step, :] = 1.0
        _apply_ink(canvas, ndimage.gaussian_filter(lines, 0.6) * 1.6, (120, 160, 215), "multiply", 0.9)
        margin = np.zeros((h, w), np.float32)
        margin[:, int(0.1 * w): int(0.1 * w) + max(1, int(2 * scale))] = 1.0
        _apply_ink(canvas, margin, (225, 90, 90), "multiply", 0.8)
    fill = spec["fill"]
    ss = 1 if spec.get("antialias", True) is False else 2
    wobble = spec.get("wobble", 2.0) * scale
    order = ["tree", "water", "road", "building", "bridge"]
    for cat in order:
        pattern: dict[str, np.ndarray] = {}  # one texture per category: every stroke of it shares the pen
        for s in shapes:
            if s.category != cat:
                continue
            color = _jitter(rng, palette[cat], 12 if spec["palette"] != "paint" else 0)
            hollow = spec.get("hollow_buildings") and cat == "building"
            cover = _shape_mask(s, (w, h), ss, wobble, rng, outline_px=max(2.0, 3.0 * scale) if hollow else 0.0)
            mode, alpha = "cover", 1.0
            if fill == "brush" and not hollow:  # paint brush: overlapping hard strokes, a few slips
                if "brush" not in pattern:
                    pattern["brush"] = _stripes((w, h), rng.uniform(0, math.pi), max(4.0, 9 * scale), 0.9, rng, 0.15)
                cover = cover * pattern["brush"]
                cover = (cover > 0.5).astype(np.float32)
            elif fill == "hatch" and not hollow:  # tablet hatching: strokes with light streaks between
                if "hatch" not in pattern:
                    period = max(4.0, rng.uniform(5, 7) * scale)
                    pattern["hatch"] = ndimage.gaussian_filter(
                        _stripes((w, h), rng.uniform(0, math.pi), period, 0.62, rng, jitter=0.1), 0.6)
                cover = cover * (0.15 + 0.85 * pattern["hatch"])
                mode, alpha = "multiply", 0.95
            elif fill == "marker":
                # Marker: transparent, overlapping passes are darker, streaky.
                if "marker" not in pattern:
                    pattern["marker"] = 0.88 + 0.12 * _stripes((w, h), rng.uniform(0, math.pi), max(4.0, 10 * scale), 0.5,
                                                               rng, 0.3)
                cover = cover * pattern["marker"]
                mode, alpha = "multiply", 0.95
            elif fill == "crayon" and not hollow:  # wax skips the paper's grain
                if "crayon" not in pattern:
                    grain = _smooth_noise(rng, (h, w), 0.8 * max(scale, 0.5))
                    pattern["crayon"] = np.clip((grain + 0.5 * _smooth_noise(rng, (h, w), 3 * scale) + 1.1) * 1.6, 0, 1)
                cover = cover * pattern["crayon"]
                mode, alpha = "multiply", 0.92
            elif fill == "watercolor":  # diluted pigment, bleeding edges, darker rims, granulation
                if "watercolor" not in pattern:
                    pattern["watercolor"] = _smooth_noise(rng, (h, w), 6 * scale) * 0.12
                    pattern["granulation"] = 1.0 + 0.12 * _smooth_noise(rng, (h, w), 1.0)
                bleed = ndimage.gaussian_filter(cover, 2.5 * scale)
                soft = np.clip(bleed * 1.4 + pattern["watercolor"] * (bleed > 0.05) - 0.2, 0, 1)
                rim = np.clip(soft - ndimage.gaussian_filter(soft, 3 * scale), 0, 1) * 2.0
                gran = pattern["granulation"]
                cover = np.clip(soft * gran * 0.75 + rim * 0.4, 0, 1)
                mode, alpha = "multiply", 0.9
            if ss == 1 and fill != "brush":
                cover = ndimage.gaussian_filter(cover, 0.5)
            _apply_ink(canvas, cover, color, mode, alpha)
    if spec.get("pencil"):  # graphite outlines over everything, overshooting a little
        for s in shapes:
            if s.kind == "poly":
                pts = s.pts
                o = _Shape(s.category, "poly", pts)
                line = _shape_mask(o, (w, h), 2, wobble * 1.2, rng, outline_px=max(1.0, 1.6 * scale))
            else:  # both banks of a river or a road
                n = np.gradient(s.pts, axis=0)[:, ::-1] * np.array([1, -1])
                n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-9)
                line = np.zeros((h, w), np.float32)
                for side in (-1, 1):
                    edge = _Shape(s.category, "line", s.pts + side * n * s.width / 2 * np.array([1, w / h]), 0.0)
                    edge.width = 1.6 * scale / w
                    line = np.maximum(line, _shape_mask(edge, (w, h), 2, wobble, rng))
            _apply_ink(canvas, line, (80, 80, 85), "multiply", 0.85)
    notes: dict = {}
    if spec.get("legend_box"):  # a key in the free corner: a box, swatches, names
        x0, y0, x1, y1 = int(0.71 * w), int(0.77 * h), int(0.98 * w), int(0.985 * h)
        box = np.zeros((h, w), np.float32)
        im = Image.new("L", (w, h), 0)
        d = ImageDraw.Draw(im)
        d.rectangle([x0, y0, x1, y1], outline=255, width=max(1, int(2 * scale)))
        row = (y1 - y0) / 5.6
        for k, cat in enumerate(CATEGORIES):
            yk = y0 + row * (0.4 + k)
            sw = np.zeros((h, w), np.float32)
            sw[int(yk + 0.15 * row): int(yk + 0.85 * row), x0 + int(0.06 * (x1 - x0)): x0 + int(0.2 * (x1 - x0))] = 1.0
            _apply_ink(canvas, sw, palette[cat], "cover")
            d.text((x0 + int(0.26 * (x1 - x0)), yk + 0.05 * row), cat, fill=255, font=_font(int(row * 0.75)))
        box = np.asarray(im, np.float32) / 255.0
        _apply_ink(canvas, box, (30, 30, 35), "cover")
        notes["legend_box_px"] = (x0, y0, x1, y1)
    if spec.get("text"):  # handwritten labels in pen
        text_px = int(0.045 * w)
        cover = _draw_text_mask((w, h), "coast town", (int(0.7 * w), int(0.86 * h)), text_px, rng.uniform(-0.1, 0.1),
                                max(0, int(scale)))
        cover = np.maximum(cover, _draw_text_mask((w, h), "river", (int(0.05 * w), int(0.1 * h)), text_px,
                                                  rng.uniform(-0.1, 0.1), max(0, int(scale))))
        _apply_ink(canvas, cover, (35, 35, 60), "cover", 0.95)
    if spec.get("photo"):  # a phone photo: uneven light, warm cast, noise, softness
        yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
        gx, gy = rng.uniform(-0.35, 0.35), rng.uniform(-0.35, 0.35)
        light = 1.0 + gx * (xx / w - 0.5) + gy * (yy / h - 0.5)
        light -= 0.35 * (((xx / w - 0.5) ** 2 + (yy / h - 0.5) ** 2) * 2.0)
        light = light * rng.uniform(0.85, 1.05)
        cast = np.array([1.04, 1.0, 0.9], np.float32)
        canvas = canvas * light[..., None] * cast
        canvas = ndimage.gaussian_filter(canvas, (0.7, 0.7, 0))
        canvas += rng.normal(0, 0.015, canvas.shape).astype(np.float32)
    if spec.get("desk"):  # the page photographed at an angle, on a dark desk (read with --deskew)
        import cv2

        W, H = int(w * 1.3), int(h * 1.3)
        desk = np.empty((H, W, 3), np.float32)
        desk[:] = np.array([0.28, 0.22, 0.18], np.float32)
        desk += (0.03 * _smooth_noise(rng, (H, W), 4.0))[..., None]
        corners = np.array([(0, 0), (w, 0), (w, h), (0, h)], np.float32)
        ox, oy = (W - w) / 2, (H - h) / 2
        quad = corners + np.array([ox, oy], np.float32) + rng.uniform(-0.07, 0.07, (4, 2)).astype(np.float32) * [w, h]
        quad = quad.astype(np.float32)
        m = cv2.getPerspectiveTransform(corners, quad)
        page = cv2.warpPerspective(canvas, m, (W, H), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT,
                                   borderValue=(-1.0, -1.0, -1.0))
        canvas = np.where(page[..., :1] < 0, desk, page)
        notes["page_quad"] = quad.tolist()
    rgb = (np.clip(canvas, 0, 1) * 255 + 0.5).astype(np.uint8)
    jpeg = None
    if spec.get("jpeg"):
        buf = io.BytesIO()
        Image.fromarray(rgb).save(buf, format="JPEG", quality=int(spec["jpeg"]))
        jpeg = buf.getvalue()
        rgb = np.asarray(Image.open(io.BytesIO(jpeg)).convert("RGB"))
    boxes = []
    for q in houses:
        p = np.asarray(_scaled(q, (w, h)))
        boxes.append((float(p[:, 0].min()), float(p[:, 1].min()), float(p[:, 0].max()), float(p[:, 1].max())))
    return MessySketch(style, rgb, truth, boxes, 1, jpeg, notes)


# --- scoring a reading against the truth (the reader is imported only here)

TARGETS = {"water_iou": 0.85, "road_iou": 0.7, "building_recall": 0.9, "building_precision": 0.9,
           "extra_bridges": 0, "forest_cover": 0.6}


def score_world(world: World, truth: MessySketch, view: str, page_hw: tuple[int, int], warnings=()) -> dict:
    """A world built from a reading of truth's sketch, against the truth laid on
    the world's grid (the oracle's own projection, written out from docs/sketch.md).

    Parameters
    ----------
    world : World
        What the compiler built from the sketch: heights (G, G) m, labels, objects;
        its options give the terrain's side and the iso view's azimuth and elevation.
    truth : MessySketch
        The drawing's truth, in page pixels.
    view : {"top", "iso"}
        How the sketch was read: a north-up map, or a picture taken with the
        isometric camera whose ground footprint fills 90% of the terrain square.
    page_hw : (int, int)
        The page's size as it was read (a deskewed photo: after deskewing); the truth
        is resized to it.
    warnings : iterable of str
        Codes the reading and the build reported, copied into the score.

    Returns
    -------
    dict
        water_iou and road_iou (the bridge deck is no road; both on the ground the
        page covers), building_recall (a truth
        house is found when built footprints cover half of it) and
        building_precision (a footprint is right when half of it lies on a truth
        house), buildings, buildings_truth, bridges, extra_bridges (beyond the drawn
        ones), forest_cover (share of the drawn wood under tree crowns), tree_iou (covered ground),
        warnings (sorted codes).
    """
    if tuple(page_hw) != truth.masks["water"].shape:
        truth = truth.resized(page_hw)
    g = world.heights_m.shape[0]
    iso = view == "iso"
    level = world.water_level_m if iso else None
    rows, cols, seen = _page_pixels(world, view, page_hw, world.heights_m if iso else None, level)
    if level is not None:  # water is drawn at its level, whatever the ground under it
        w_rows, w_cols, w_seen = _page_pixels(world, view, page_hw, np.full((g, g), level), None)
    else:
        w_rows, w_cols, w_seen = rows, cols, seen

    def on_ground(mask, water_mask=False):
        r, c, ok = (w_rows, w_cols, w_seen) if water_mask else (rows, cols, seen)
        out = np.zeros((g, g), bool)
        out[ok] = mask[r[ok], c[ok]]
        return out

    t = {k: on_ground(m, k == "water") for k, m in truth.masks.items()}
    water = world.labels == CLASSES.index("water")
    road = world.labels == CLASSES.index("road")
    t_road = t["road"] & ~t["water"] & ~t["bridge"]
    u = np.arange(g) * (world.options.terrain_size_m / (g - 1))
    zz, xx = np.meshgrid(world.z0_m + u, world.x0_m + u, indexing="ij")
    foot = np.zeros((g, g), np.int32)
    crowns = np.zeros((g, g), bool)
    k = 0
    for obj in world.objects:
        if obj.shape == "box":
            k += 1
            foot[_inside(obj.footprint_m, world, g)] = k
        elif obj.shape == "tree":
            x, _, z = obj.position_m
            r = obj.size_m[0] / 2
            crowns |= (xx - x) ** 2 + (zz - z) ** 2 <= r * r
    # Each truth house laid on the ground on its own (over relief, one house can land in pieces).
    h_px, w_px = truth.masks["water"].shape
    found = 0
    for x0, y0, x1, y1 in truth.buildings:
        one = np.zeros((h_px, w_px), bool)
        one[int(y0):int(np.ceil(y1)) + 1, int(x0):int(np.ceil(x1)) + 1] = True
        house = on_ground(one & truth.masks["building"])
        found += bool(house.any() and (foot[house] > 0).mean() >= 0.5)
    n_t = len(truth.buildings)
    right = sum(1 for j in range(1, k + 1) if (foot == j).any() and t["building"][foot == j].mean() >= 0.5)
    bridges = sum(o.shape == "deck" for o in world.objects)

    def _iou(a, b):
        union = (a | b).sum()
        return float((a & b).sum() / union) if union else 1.0

    # Water, roads and woods beyond the page run on as the builder continues them: the
    # truth knows nothing there, so they are scored on the ground the page covers.
    return {"water_iou": _iou(water & seen, t["water"]), "road_iou": _iou(road & seen, t_road),
            "building_recall": found / max(n_t, 1), "building_precision": right / k if k else (1.0 if n_t == 0 else 0.0),
            "buildings": k, "buildings_truth": n_t, "bridges": bridges, "extra_bridges": max(0, bridges - truth.bridges),
            "forest_cover": float(crowns[t["tree"]].mean()) if t["tree"].any() else 1.0, "tree_iou": _iou(crowns & seen, t["tree"]),
            "warnings": sorted(set(warnings))}


def _page_pixels(world: World, view: str, page_hw: tuple[int, int], heights_m: np.ndarray | None,
                 level_m: float | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(rows, cols) int64 (G, G) of the page pixel each grid vertex of the world
    shows, and where that pixel is on the page (bool (G, G)), by docs/sketch.md.

    top: the page padded to a square is the terrain, north up, each vertex the pixel
    its cell's center falls in. iso: the orthographic camera of scene format v1 at
    the world's azimuth and elevation, centered on the origin, whose footprint on
    y = 0 fills 90% of the terrain square; a vertex is seen at heights_m (None: 0),
    raised to level_m where given (the water's surface hides the ground below it)."""
    g = world.heights_m.shape[0]
    h, w = page_hw
    if view == "top":
        side = max(h, w)
        idx = np.minimum(((np.arange(g) + 0.5) * side / g).astype(int), side - 1)
        rows = np.broadcast_to((side - 1 - idx)[:, None] - (side - h) // 2, (g, g))
        cols = np.broadcast_to(idx[None, :] - (side - w) // 2, (g, g))
    else:
        o = world.options
        a, e = math.radians(o.azimuth_deg), math.radians(o.elevation_deg)
        per_s = max(w * abs(math.cos(a)) + h * abs(math.sin(a)) / math.sin(e),
                    w * abs(math.sin(a)) + h * abs(math.cos(a)) / math.sin(e))
        s = 0.9 * o.terrain_size_m / per_s
        _, right, up = camera_vectors(a, e)
        u = world.x0_m + np.arange(g) * o.terrain_size_m / (g - 1)
        zz, xx = np.meshgrid(u, u, indexing="ij")
        yy = np.zeros_like(xx) if heights_m is None else np.asarray(heights_m, np.float64)
        if level_m is not None:
            yy = np.maximum(yy, level_m)
        p = np.stack([xx, yy, zz], axis=-1)
        cols = np.rint(p @ right / s + w / 2 - 0.5).astype(np.int64)
        rows = np.rint(h / 2 - 0.5 - p @ up / s).astype(np.int64)
    seen = (rows >= 0) & (rows < h) & (cols >= 0) & (cols < w)
    return rows, cols, seen


def _inside(poly, world: World, g: int) -> np.ndarray:
    """bool (G, G): grid vertices of the world inside a world (x, z) polygon."""
    from skimage.draw import polygon

    cell = world.options.terrain_size_m / (g - 1)
    p = np.asarray(poly, np.float64)
    out = np.zeros((g, g), bool)
    rr, cc = polygon((p[:, 1] - world.z0_m) / cell, (p[:, 0] - world.x0_m) / cell, out.shape)
    out[rr, cc] = True
    return out


def meets(score: dict) -> dict[str, bool]:
    """Which targets a score meets. Road: 0.7, or within 10% of the ceiling (what a
    perfect reading gets) where that is lower."""
    out = {}
    for key, target in TARGETS.items():
        if key == "road_iou" and "road_iou_ceiling" in score:
            target = min(target, 0.9 * score["road_iou_ceiling"])
        out[key] = score[key] <= target if key == "extra_bridges" else score[key] >= target
    return out


def main(argv=None) -> int:
    """python -m sketch2scene.synth.messy FOLDER [SEED]: draw one sketch of every style."""
    import sys
    from pathlib import Path

    args = sys.argv[1:] if argv is None else argv
    folder = Path(args[0] if args else "build/messy")
    seed = int(args[1]) if len(args) > 1 else 0
    folder.mkdir(parents=True, exist_ok=True)
    for style in STYLES:
        print(f"wrote {draw_messy(style, seed).save(folder / style)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
