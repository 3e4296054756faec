"""Read a sketch picture: paper, pencil, marker, paint, phone photos.

Top to bottom: the paper and its lighting are estimated and divided out (paper.py);
each pixel is classified in CIELAB by hue and chroma (lightness only separates
same-hue legend entries); low-chroma pixels are paper, gray ink or dark ink by
lightness, and gray ink is a road only where its stroke is wide enough to be an
area; then the shapes are cleaned: gaps inside hatched or grainy fills are closed,
closed outlines of area categories are filled, thin lines (pencil, ink outlines,
text, paper rulings) are boundaries or annotations, and unsure pixels at a
region's edge (anti-aliasing, JPEG ringing, outlines, overlapping inks) join that
region. Colors that match no legend entry are counted by color (S2S-W120).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from ..defaults import (SKETCH_ALPHA_BLANK_BELOW, SKETCH_DEFAULT_LEGEND, SKETCH_DEFAULT_SHADES, SKETCH_FAINT_INK_MIN,
                        SKETCH_FAINT_READ_SHARE, SKETCH_LINES_WARN, SKETCH_MODE_FILTER_PX, SketchReadOptions)
from ..errors import Problem
from .legend import BLANK, ROLE_BRIDGE, ROLE_ROAD, Legend, category_role, default_legend
from .paper import Paper, estimate_paper, white_balance

# Raw classes below BLANK (-1, paper): what a pixel is when it is no category.
UNMATCHED, DARK, UNSURE = -2, -3, -4


@dataclass
class Reading:
    """What the reader saw. cat: int16 (H, W), category index or BLANK; confidence:
    float32 (H, W) 0..1 (1 = a clear legend hue; edge pixels given to a neighbour and
    filled outlines 0.5); ink_share: category -> share of the page whose color matched
    it before any shape rule; read_share: after; unmatched: [{hex, px, share}]."""

    categories: list[str]
    cat: np.ndarray
    confidence: np.ndarray
    paper: Paper
    unmatched_px: int = 0
    unmatched: list[dict] = field(default_factory=list)
    ink_share: dict[str, float] = field(default_factory=dict)
    read_share: dict[str, float] = field(default_factory=dict)
    lines_share: float = 0.0  # share of the page read as thin lines (outlines, text, rulings)
    filled_outlines: dict[str, int] = field(default_factory=dict)
    ruled: int = 0  # paper rulings (grid or lined paper) removed: rows + columns
    key_box: tuple[int, int, int, int] | None = None  # a legend box drawn on the page (x0, y0, x1, y1), px
    custom_legend: bool = False  # the user's legend, not the default one
    warnings: list[Problem] = field(default_factory=list)

    def summary(self) -> dict:
        """JSON-ready facts for the build report."""
        conf = {}
        for k, c in enumerate(self.categories):
            m = self.cat == k
            if m.any():
                conf[c] = round(float(self.confidence[m].mean()), 3)
        return {"paper_rgb": "#%02x%02x%02x" % self.paper.rgb, "paper_unevenness": round(self.paper.unevenness, 3),
                "ink_share": {k: round(v, 4) for k, v in self.ink_share.items()},
                "read_share": {k: round(v, 4) for k, v in self.read_share.items()},
                "confidence": conf, "lines_share": round(self.lines_share, 4),
                "filled_outlines": self.filled_outlines, "unmatched": self.unmatched, "rulings": self.ruled,
                "legend_box_px": list(self.key_box) if self.key_box else None, "custom_legend": self.custom_legend}


def _lab(srgb01: np.ndarray) -> np.ndarray:
    from skimage.color import rgb2lab

    return rgb2lab(np.asarray(srgb01, np.float64).reshape(-1, 1, 3)).reshape(-1, 3)


def _references(legend: Legend) -> tuple[np.ndarray, np.ndarray]:
    """(Lab (R, 3), category index (R,)) of every legend color, blank ones as BLANK;
    the default legend also gets its common shades."""
    cols, cats = [], []
    is_default = legend == default_legend()
    for k, (name, entries) in enumerate(zip(legend.categories, legend.colors_srgb)):
        extra = SKETCH_DEFAULT_SHADES.get(name, ()) if is_default and name in SKETCH_DEFAULT_LEGEND else ()
        for c in tuple(entries) + tuple(extra):
            cols.append(c)
            cats.append(k)
    for c in legend.blank_srgb:
        cols.append(c)
        cats.append(BLANK)
    return _lab(np.array(cols, np.float64) / 255.0), np.array(cats, np.int16)


def _classify_colors(lab: np.ndarray, refs: np.ndarray, ref_cat: np.ndarray, ro: SketchReadOptions):
    """Per color (N, 3) Lab: (class (N,) int16, confidence (N,) float32)."""
    L, a, b = lab[:, 0], lab[:, 1], lab[:, 2]
    C = np.hypot(a, b)
    h = np.degrees(np.arctan2(b, a))
    r_C = np.hypot(refs[:, 1], refs[:, 2])
    r_h = np.degrees(np.arctan2(refs[:, 2], refs[:, 1]))
    chromatic_ref = r_C >= ro.chroma_min
    out = np.full(len(lab), BLANK, np.int16)
    conf = np.ones(len(lab), np.float32)
    needed = ro.chroma_min + ro.dark_chroma_gain * np.maximum(0.0, ro.dark_chroma_below_l - L)
    chromatic = C >= needed
    if chromatic_ref.any() and chromatic.any():
        idx = np.nonzero(chromatic)[0]
        dh = np.abs((h[idx, None] - r_h[None, chromatic_ref] + 180.0) % 360.0 - 180.0)
        tol = ro.hue_tolerance_deg * np.maximum(1.0, ro.hue_widen_below_chroma / C[idx])[:, None]
        dL = L[idx, None] - refs[None, chromatic_ref, 0]
        score = np.hypot(dh / tol, dL / ro.lightness_tolerance)
        cats = ref_cat[chromatic_ref]
        best = np.argmin(score, axis=1)
        s1 = score[np.arange(len(idx)), best]
        other = np.where(cats[None, :] == cats[best][:, None], np.inf, score)
        s2 = other.min(axis=1)
        matched = s1 <= 1.0
        out[idx] = np.where(matched, cats[best], UNMATCHED)
        conf[idx] = np.where(matched, np.clip(1.0 - s1, 0, 1) * 0.5 + 0.5 * np.clip((s2 - s1) / 0.5, 0, 1), 0.0)
    grey = ~chromatic
    if grey.any():
        idx = np.nonzero(grey)[0]
        Lg = L[idx]
        cls = np.full(len(idx), UNSURE, np.int16)
        gray_ref = ~chromatic_ref & (ref_cat >= 0)
        if gray_ref.any():
            dL = np.abs(Lg[:, None] - refs[None, gray_ref, 0])
            nearest = np.argmin(dL, axis=1)
            cls = np.where(dL[np.arange(len(idx)), nearest] <= ro.gray_lightness_tolerance, ref_cat[gray_ref][nearest],
                           UNSURE).astype(np.int16)
            conf[idx] = np.clip(1.0 - dL[np.arange(len(idx)), nearest] / ro.gray_lightness_tolerance, 0, 1) * 0.5 + 0.5
        dark = Lg < ro.dark_lightness
        light = Lg >= ro.paper_lightness
        # A gray legend color darker than pen ink (a black category) keeps its pixels.
        dark_cat = gray_ref.any() and refs[gray_ref, 0].min() < ro.dark_lightness
        cls = np.where(light, BLANK, np.where(dark & ~(dark_cat & (cls >= 0)), DARK, cls))
        out[idx] = cls
    return out, conf


# Which role is drawn on top where inks overlap.
_LAYER_ORDER = ("bridge", "road", "prefab", "tree", "ground", "water")


def _morph(mask: np.ndarray, se: np.ndarray, op: str) -> np.ndarray:
    """Binary morphology by OpenCV (fast for the large structuring elements a 1024 px
    picture needs); outside the picture never erodes or dilates what is inside."""
    import cv2

    kernel = se.astype(np.uint8)
    mirrored = np.ascontiguousarray(kernel[::-1, ::-1])
    kh, kw = kernel.shape
    a, b = (kw // 2, kh // 2), (kw - 1 - kw // 2, kh - 1 - kh // 2)  # anchors of the kernel and its mirror
    m = mask.astype(np.uint8)
    rep = dict(borderType=cv2.BORDER_REPLICATE)
    if op == "dilate":
        out = cv2.dilate(m, kernel, anchor=a, borderType=cv2.BORDER_CONSTANT, borderValue=0)
    elif op == "open":  # even kernels too: the dilation undoes the erosion's offset
        out = cv2.dilate(cv2.erode(m, kernel, anchor=a, **rep), mirrored, anchor=b, **rep)
    else:
        out = cv2.erode(cv2.dilate(m, kernel, anchor=a, **rep), mirrored, anchor=b, **rep)
    return out.astype(bool)


def _edt(mask: np.ndarray) -> np.ndarray:
    """Euclidean distance of each set pixel to the nearest unset one (OpenCV)."""
    import cv2

    return cv2.distanceTransform(mask.astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)


def _square(n: int) -> np.ndarray:
    return np.ones((n, n), bool)


def _disk(r: int) -> np.ndarray:
    yy, xx = np.mgrid[-r:r + 1, -r:r + 1]
    return xx * xx + yy * yy <= r * r + 0.5


def _hex(rgb01) -> str:
    v = np.clip(np.rint(np.asarray(rgb01) * 255), 0, 255).astype(int)
    return "#%02x%02x%02x" % tuple(v)


def read_picture(rgba: np.ndarray, legend: Legend, ro: SketchReadOptions | None = None, file: str | None = None) -> Reading:
    """Read a sketch picture with a legend.

    A picture with a side over ro.max_read_px is read box-filtered down by a whole
    factor and its categories scaled back up (the ground grid never samples it finer).

    Parameters
    ----------
    rgba : (H, W, 3) or (H, W, 4) uint8
        The picture, sRGB, row 0 = top; alpha under SKETCH_ALPHA_BLANK_BELOW is blank.
    legend : Legend
        The categories' colors and the paper's.
    ro : SketchReadOptions, optional
        The reader's thresholds; None: the defaults.
    file : str, optional
        The picture's path, named in the reading's warnings.

    Returns
    -------
    Reading
        cat int16 (H, W) (category index or BLANK) and confidence float32 (H, W) 0..1
        at the picture's full size; unmatched pixel counts scaled to it.
    """
    ro = ro or SketchReadOptions()
    h, w = rgba.shape[:2]
    f = int(np.ceil(max(h, w) / ro.max_read_px))
    if f > 1:
        from PIL import Image

        mode = "RGBA" if rgba.shape[-1] == 4 else "RGB"
        small = np.asarray(Image.fromarray(np.ascontiguousarray(rgba), mode).resize(
            (max(16, w // f), max(16, h // f)), Image.Resampling.BOX))
        r = _read(small, legend, ro, file)
        up = lambda a: np.repeat(np.repeat(a, f, axis=0), f, axis=1)  # noqa: E731
        pad = lambda a: np.pad(a, ((0, max(0, h - a.shape[0])), (0, max(0, w - a.shape[1]))), mode="edge")[:h, :w]  # noqa: E731
        r.cat, r.confidence = pad(up(r.cat)), pad(up(r.confidence))
        r.unmatched_px *= f * f
        for u in r.unmatched:
            u["px"] *= f * f
        return r
    return _read(rgba, legend, ro, file)


def _read(rgba: np.ndarray, legend: Legend, ro: SketchReadOptions, file: str | None) -> Reading:
    rgb = np.ascontiguousarray(rgba[..., :3])
    h, w = rgb.shape[:2]
    n_cat = len(legend.categories)
    page = float(h * w)
    paper = estimate_paper(rgb)
    wb = white_balance(rgb, paper)
    q = np.clip(np.rint(wb * 255), 0, 255).astype(np.uint32)
    packed = (q[..., 0] << 16) | (q[..., 1] << 8) | q[..., 2]
    unique, inverse = np.unique(packed.reshape(-1), return_inverse=True)
    u_rgb = np.stack([(unique >> 16) & 255, (unique >> 8) & 255, unique & 255], -1) / 255.0
    refs, ref_cat = _references(legend)
    u_cls, u_conf = _classify_colors(_lab(u_rgb), refs, ref_cat, ro)
    raw = u_cls[inverse].reshape(h, w)
    conf = u_conf[inverse].reshape(h, w).astype(np.float32)
    if rgba.shape[-1] == 4:
        raw = np.where(rgba[..., 3] < SKETCH_ALPHA_BLANK_BELOW, BLANK, raw).astype(np.int16)
    raw, ruled = _drop_rulings(raw, ro)
    raw, key_box = _drop_legend_box(raw, n_cat, ro)
    ink_share = {c: float((raw == k).sum() / page) for k, c in enumerate(legend.categories)}

    side = min(h, w)
    w_min = max(2, int(round(ro.min_width_frac * side)))
    r_gap = max(1, int(round(ro.gap_frac * side)))
    d_fringe = max(2, int(round(ro.fringe_frac * side)))
    min_region = max(4, int(ro.min_region_frac * page))
    roles = [category_role(c) for c in legend.categories]

    cat = np.where(raw >= 0, raw, BLANK).astype(np.int16)
    # Pixels no category claims yet; pen ink stays out (letters would close into blobs).
    free = (raw == BLANK) | (raw == UNSURE)
    # 1. Gaps inside hatched, streaky or grainy fills: a closing per category, into free pixels only.
    for k in range(n_cat):
        m = cat == k
        if not m.any():
            continue
        closed = _morph(m, _disk(r_gap), "close")
        add = closed & free & ~m
        cat[add] = k
        conf[add] = 0.5
        free &= ~add
    lines = np.zeros((h, w), bool)
    # 2. Holes: small ones are gaps; a closed outline of an area category (a house drawn
    #    as a rectangle) is filled. Roads and bridges are lines by nature: never filled.
    filled_outlines: dict[str, int] = {}
    for k in range(n_cat):
        m = cat == k
        if not m.any():
            continue
        holes = ndimage.binary_fill_holes(m) & ~m
        if not holes.any():
            continue
        hl, nh = ndimage.label(holes)
        sizes = ndimage.sum_labels(np.ones_like(hl), hl, np.arange(1, nh + 1))
        small = np.concatenate([[False], sizes <= (4 * w_min) ** 2])[hl]
        fill = small & (cat == BLANK)
        if roles[k] not in (ROLE_ROAD, ROLE_BRIDGE):
            ml, nm = ndimage.label(m, structure=_square(3))
            comp_px = ndimage.sum_labels(np.ones_like(ml), ml, np.arange(1, nm + 1))
            for j, sl in enumerate(ndimage.find_objects(ml), start=1):
                if comp_px[j - 1] < 4 * w_min * w_min:
                    continue
                comp = ml[sl] == j
                inside = ndimage.binary_fill_holes(comp) & ~comp
                n_holes = ndimage.label(inside)[1]
                if (inside.sum() < ro.outline_min_hole * comp.sum() or n_holes > ro.outline_max_holes
                        or inside.sum() > ro.outline_max_page * page):
                    continue  # a blob with holes, or a ruling's grid of cells, not an outline
                target = inside & (cat[sl] < 0)
                if target.sum() < ro.outline_min_blank * inside.sum():
                    continue  # the hole holds other categories: a ring around something
                fill[sl] |= target
                filled_outlines[legend.categories[k]] = filled_outlines.get(legend.categories[k], 0) + 1
        cat[fill] = k
        conf[fill] = 0.5
    # 3. Thin lines are not areas: what an opening removes is a line (pencil, outline,
    #    text, ruling, a gray rim along a bank). Small specks go too.
    for k in range(n_cat):
        m = cat == k
        if not m.any():
            continue
        core = _morph(m, _square(w_min), "open")
        lab_, n = ndimage.label(core, structure=_square(3))
        if n:
            sizes = ndimage.sum_labels(np.ones_like(lab_), lab_, np.arange(1, n + 1))
            core = np.concatenate([[False], sizes >= min_region])[lab_]
        thin = m & ~core
        cat[thin] = BLANK
        lines |= thin
    # Gray ink hugging a colored region or pen ink, no wider than a blurred pen line,
    # is an outline, a halo or a letter's edge; a gray stroke on its own stays.
    gray_cats = [k for k in range(n_cat) if (ref_cat == k).any()
                 and np.all(np.hypot(refs[ref_cat == k, 1], refs[ref_cat == k, 2]) < ro.chroma_min)]
    colored = np.isin(cat, [k for k in range(n_cat) if k not in gray_cats]) | (raw == DARK)
    if gray_cats and colored.any():
        near_color = _edt(~colored) <= ro.gray_rim_width_mins * w_min
        for k in gray_cats:
            m = cat == k
            if not m.any():
                continue
            depth = _edt(m)
            lab_, n = ndimage.label(m, structure=_square(3))
            for j, sl in enumerate(ndimage.find_objects(lab_), start=1):
                comp = lab_[sl] == j
                if (depth[sl][comp].max() <= ro.gray_rim_width_mins * w_min
                        and near_color[sl][comp].mean() >= ro.gray_rim_near_color):
                    cat[sl][comp] = BLANK
                    lines[sl] |= comp
    unmatched_m = raw == UNMATCHED
    unmatched_core = _morph(unmatched_m, _square(w_min), "open") if unmatched_m.any() else unmatched_m
    lines |= unmatched_m & ~unmatched_core
    dark = raw == DARK
    lines |= dark | (raw == UNSURE)
    # 4. Unsure pixels next to a region join it: anti-aliased fringes, JPEG ringing,
    #    outlines around fills; inks overlapping into near-black join their neighbours
    #    whole (a dark blob touching regions, not a thin line).
    unsure = (cat == BLANK) & lines
    has = cat >= 0
    if has.any() and unsure.any():
        dist, (ri, ci) = ndimage.distance_transform_edt(~has, return_indices=True)
        # An outline between a region and bare paper is the region's edge: its inner
        # half joins the region, the outer half stays paper.
        paper_px = (cat == BLANK) & ~lines
        to_paper = _edt(~paper_px) if paper_px.any() else np.full(dist.shape, np.inf)
        near = unsure & (dist <= d_fringe) & (dist < to_paper)
        cat[near] = cat[ri[near], ci[near]]
        conf[near] = 0.5
        # Inks overlapping into near-black: the blob is what was drawn over the rest
        # (a bridge over water, a road over a river), so it goes whole to the top-most
        # role among its neighbours.
        blobs = _morph(dark & unsure & ~near, _square(2 * w_min), "open") if dark.any() else dark
        if blobs.any():
            bl, nb = ndimage.label(_morph(blobs, _square(3), "dilate") & dark & unsure & ~near)
            ring = _square(2 * d_fringe + 1)
            for j, sl in enumerate(ndimage.find_objects(bl), start=1):
                pad = (slice(max(sl[0].start - d_fringe, 0), sl[0].stop + d_fringe),
                       slice(max(sl[1].start - d_fringe, 0), sl[1].stop + d_fringe))
                comp = bl[pad] == j
                around = _morph(comp, ring, "dilate") & ~comp
                neighbours = [int(k) for k in np.unique(cat[pad][around]) if k >= 0]
                if not neighbours:
                    continue
                top = min(neighbours, key=lambda k: _LAYER_ORDER.index(roles[k]) if roles[k] in _LAYER_ORDER else 9)
                cat[pad][comp] = top
                conf[pad][comp] = 0.5
                lines[pad] &= ~comp
        lines &= ~near
    # 5. Where inks cross (a bridge drawn over a road over a river), the mix can look
    #    like a third category: a small piece set in two or more other categories
    #    goes to the top-most of them when that one lies above it.
    _crossing_pieces(cat, conf, roles, n_cat, page, ro)
    # 6. A 3 x 3 majority removes the last specks without moving edges.
    cat = _mode_filter(cat, n_cat)
    conf = np.where(cat >= 0, conf, 1.0).astype(np.float32)

    unmatched_px = int(unmatched_core.sum())
    unmatched = _unmatched_colors(wb, unmatched_core, page, ro)
    reading = Reading(list(legend.categories), cat, conf, paper, unmatched_px, unmatched, ink_share,
                      {c: float((cat == k).sum() / page) for k, c in enumerate(legend.categories)},
                      float(lines.sum() / page), filled_outlines, ruled=ruled, key_box=key_box,
                      custom_legend=legend != default_legend())
    reading.warnings = reading_warnings(reading, file, w_min, ro.unmatched_min_share)
    return reading


def _layer(role) -> int:
    return _LAYER_ORDER.index(role) if role in _LAYER_ORDER else len(_LAYER_ORDER)


def _crossing_pieces(cat: np.ndarray, conf: np.ndarray, roles: list, n_cat: int, page: float,
                     ro: SketchReadOptions) -> None:
    ring_se = _square(5)
    for k in range(n_cat):
        lab, n = ndimage.label(cat == k, structure=_square(3))
        if not n:
            continue
        sizes = ndimage.sum_labels(np.ones_like(lab), lab, np.arange(1, n + 1))
        for j, sl in enumerate(ndimage.find_objects(lab), start=1):
            if sizes[j - 1] > ro.crossing_max_page * page:
                continue
            pad = (slice(max(sl[0].start - 2, 0), sl[0].stop + 2), slice(max(sl[1].start - 2, 0), sl[1].stop + 2))
            comp = lab[pad] == j
            ring = _morph(comp, ring_se, "dilate") & ~comp
            around = cat[pad][ring]
            others = [int(v) for v in np.unique(around) if v >= 0 and v != k]
            if len(others) < 2 or (around >= 0).mean() < ro.crossing_min_around:
                continue
            top = min(others, key=lambda v: _layer(roles[v]))
            if _layer(roles[top]) < _layer(roles[k]):
                cat[pad][comp] = top
                conf[pad][comp] = 0.5


def _drop_rulings(raw: np.ndarray, ro: SketchReadOptions) -> tuple[np.ndarray, int]:
    """Grid or lined paper: rows (columns) where thin ink, at most 3 px across, runs
    along over ro.ruling_min_run of the page, ro.ruling_min_lines or more of them,
    are rulings: read as paper."""
    ink = raw != BLANK
    out = raw.copy()
    n = 0
    for axis in (0, 1):
        se = np.ones((4, 1) if axis == 0 else (1, 4), bool)  # across the ruling
        thin = ink & ~_morph(ink, se, "open")
        frac = thin.mean(axis=1 - axis)
        rows = frac > ro.ruling_min_run
        if ndimage.label(rows)[1] >= ro.ruling_min_lines:  # rulings repeat; one long line is a drawn line
            rows = ndimage.binary_dilation(rows, iterations=1) & (frac > ro.ruling_extend_run)
            sel = thin & (rows[:, None] if axis == 0 else rows[None, :])
            out[sel] = BLANK
            n += int(ndimage.label(rows)[1])
    return out, n


def _drop_legend_box(raw: np.ndarray, n_cat: int, ro: SketchReadOptions
                     ) -> tuple[np.ndarray, tuple[int, int, int, int] | None]:
    """A key drawn on the page: a closed rectangle of pen ink holding small swatches of
    ro.key_min_swatches or more categories. Its inside is the key, not scene content."""
    dark = raw == DARK
    if not dark.any():
        return raw, None
    h, w = raw.shape
    lab, n = ndimage.label(dark, structure=_square(3))
    for j, sl in enumerate(ndimage.find_objects(lab), start=1):
        bh, bw = sl[0].stop - sl[0].start, sl[1].stop - sl[1].start
        if bh < ro.key_min_side * h or bw < ro.key_min_side * w or bh * bw > ro.key_max_area * h * w:
            continue
        comp = lab[sl] == j
        inside = ndimage.binary_fill_holes(comp) & ~comp
        if inside.sum() < ro.key_min_closed * bh * bw:
            continue  # not a closed rectangle
        cats = [k for k in range(n_cat) if (raw[sl][inside] == k).sum() > ro.key_swatch_min * inside.sum()]
        if len(cats) < ro.key_min_swatches:
            continue
        out = raw.copy()
        region = out[sl]
        region[inside | comp] = BLANK
        return out, (sl[1].start, sl[0].start, sl[1].stop, sl[0].stop)
    return raw, None


def _mode_filter(cat: np.ndarray, n_categories: int, size: int = SKETCH_MODE_FILTER_PX) -> np.ndarray:
    votes = np.stack([ndimage.uniform_filter((cat == k).astype(np.float32), size, mode="nearest")
                      for k in range(-1, n_categories)])
    return (np.argmax(votes, axis=0) - 1).astype(np.int16)


def _unmatched_colors(wb: np.ndarray, mask: np.ndarray, page: float, ro: SketchReadOptions) -> list[dict]:
    """The unmatched ink grouped by hue (30 degree bins), largest first: its median
    color after white balance (what a legend entry for it should say)."""
    if not mask.any():
        return []
    px = wb[mask]
    lab = _lab(px)
    hue_bin = (np.degrees(np.arctan2(lab[:, 2], lab[:, 1])) % 360 // 30).astype(int)
    out = []
    for b in np.unique(hue_bin):
        sel = hue_bin == b
        out.append({"hex": _hex(np.median(px[sel], axis=0)), "px": int(sel.sum()), "share": round(float(sel.sum() / page), 4)})
    out.sort(key=lambda d: -d["px"])
    return out[:4]


def reading_warnings(r: Reading, file: str | None, w_min: int, min_share: float = 0.001) -> list[Problem]:
    """What a user could fix about the drawing or the legend, each saying how."""
    out = []
    for u in r.unmatched:
        if u["share"] >= min_share:
            out.append(Problem(
                "S2S-W120", f"{u['px']} px ({100 * u['share']:.1f}% of the page) of ink like {u['hex']} match no legend "
                f"color and were read as blank; if it means something, name it in a legend: --legend FILE with "
                f"{{\"name\": \"water\", \"colors\": [\"{u['hex']}\"]}} (or another category)",
                file=file, actual=u["hex"], expected="a legend color"))
    if r.key_box:
        out.append(Problem("S2S-W127", f"a legend box drawn at x {r.key_box[0]}..{r.key_box[2]}, y {r.key_box[1]}..{r.key_box[3]} "
                           f"px was read as a key, not as scene content; to have its colors read, write them in a "
                           f"--legend file", file=file, actual=list(r.key_box)))
    for name, n in sorted(r.filled_outlines.items()):
        out.append(Problem("S2S-W122", f"{n} closed {name} outline(s) were read as filled {name} areas; fill them in, "
                           f"or draw an open line, to say otherwise", file=file, actual=n))
    if r.lines_share > SKETCH_LINES_WARN:
        out.append(Problem("S2S-W123", f"{100 * r.lines_share:.1f}% of the page is thin lines (pencil, outlines, text, "
                           f"paper rulings) read as annotations, not areas; a road or river must be drawn at least "
                           f"{w_min} px wide to count", file=file, actual=round(r.lines_share, 4)))
    for name in r.categories:
        ink, read = r.ink_share.get(name, 0.0), r.read_share.get(name, 0.0)
        if ink >= SKETCH_FAINT_INK_MIN and read < SKETCH_FAINT_READ_SHARE * ink:
            out.append(Problem("S2S-W124", f"{100 * ink:.1f}% of the page has {name} color but only {100 * read:.1f}% "
                               f"was read as {name} areas (faint or thin strokes); fill {name} areas solidly "
                               f"or with stronger ink", file=file, actual=round(read, 4), expected=round(ink, 4)))
    return out
