"""Sketch legends: which stroke color means which category.

The default is the paper's color code (blue water, yellow building, orange bridge,
gray road, green trees). Colors are matched in CIELAB with lightness down-weighted,
so light and dark shades of one hue, anti-aliased edges and hand-drawn drift land on
the intended category; white, black outlines and transparency are blank.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import jsonio
from ..defaults import (
    CATEGORY_MAP,
    CLASS_TO_CATEGORY,
    SKETCH_ALPHA_BLANK_BELOW,
    SKETCH_BLANK_COLORS,
    SKETCH_DEFAULT_LEGEND,
    SKETCH_FALLBACK_PALETTE,
    SKETCH_HALO_MAX_PX,
    SKETCH_HALO_NEAR_INK_PX,
    SKETCH_MODE_FILTER_PX,
    SKETCH_RIM_PX,
    SketchOptions,
)
from ..errors import Problem, S2SError

LEGEND_FORMAT = "sketch2scene.legend/1"
BLANK = -1

# What a category does in the layout. Water, roads and bridges shape the terrain;
# prefab and tree kinds become objects; terrain classes paint the ground.
ROLE_WATER, ROLE_ROAD, ROLE_BRIDGE, ROLE_PREFAB, ROLE_TREE, ROLE_GROUND = "water", "road", "bridge", "prefab", "tree", "ground"


def category_role(category: str) -> str | None:
    """What the world builder does with a category's strokes: ROLE_WATER, ROLE_ROAD,
    ROLE_BRIDGE, ROLE_TREE, ROLE_PREFAB (by the category map's kind), ROLE_GROUND
    (a terrain material), or None (not understood)."""
    if category in ("water", "river", "lake", "sea", "ocean"):
        return ROLE_WATER
    if category in ("road", "path", "street"):
        return ROLE_ROAD
    if category == "bridge":
        return ROLE_BRIDGE
    kind = CATEGORY_MAP.get(category, {}).get("kind")
    if kind == "tree":
        return ROLE_TREE
    if kind == "prefab":
        return ROLE_PREFAB
    if category in CLASS_TO_CATEGORY:
        return ROLE_GROUND
    return None


@dataclass(frozen=True)
class Legend:
    """Which stroke colors mean which category, and the paper's blank colors."""

    categories: tuple[str, ...]  # channel order
    colors_srgb: tuple[tuple[tuple[int, int, int], ...], ...]  # per category, one or more 0..255 colors
    blank_srgb: tuple[tuple[int, int, int], ...]


def default_legend() -> Legend:
    """The paper's color code (defaults.SKETCH_DEFAULT_LEGEND), white and black blank."""
    return Legend(tuple(SKETCH_DEFAULT_LEGEND), tuple((tuple(c),) for c in SKETCH_DEFAULT_LEGEND.values()),
                  tuple(tuple(c) for c in SKETCH_BLANK_COLORS))


def _hex(value, file: str, pointer: str) -> tuple[int, int, int]:
    if isinstance(value, str) and len(value) == 7 and value[0] == "#":
        try:
            return tuple(int(value[i:i + 2], 16) for i in (1, 3, 5))  # type: ignore[return-value]
        except ValueError:
            pass
    raise S2SError(Problem("S2S-E121", "a color must be '#rrggbb'", file=file, pointer=pointer, actual=value))


def load_legend(path: Path) -> Legend:
    """A legend JSON: {"format": "sketch2scene.legend/1", "categories": [{"name", "colors": ["#rrggbb", ...]}],
    "blank": ["#rrggbb", ...]} (blank defaults to white and black)."""
    file = str(path)
    doc = jsonio.read_json_file(path, code="S2S-E121", what="legend")
    problems = jsonio.schema_problems(doc, "legend.schema.json", file=file, code="S2S-E121")
    if problems:
        raise S2SError(problems)
    names, colors = [], []
    for k, entry in enumerate(doc["categories"]):
        name = entry["name"]
        if category_role(name) is None:
            raise S2SError(Problem("S2S-E121", "unknown sketch category (not water, road, bridge, a building, tree or "
                                   "terrain class of the category map)", file=file, pointer=f"/categories/{k}/name", actual=name))
        if name in names:
            raise S2SError(Problem("S2S-E121", "category listed twice", file=file, pointer=f"/categories/{k}/name", actual=name))
        names.append(name)
        colors.append(tuple(_hex(c, file, f"/categories/{k}/colors/{j}") for j, c in enumerate(entry["colors"])))
    blank = tuple(_hex(c, file, f"/blank/{j}") for j, c in enumerate(doc.get("blank", ["#ffffff", "#000000"])))
    return Legend(tuple(names), tuple(colors), blank)


def _lab(rgb_u8: np.ndarray) -> np.ndarray:
    from skimage.color import rgb2lab

    return rgb2lab(np.asarray(rgb_u8, dtype=np.float64).reshape(-1, 1, 3) / 255.0).reshape(-1, 3)


def classify_colors(rgb: np.ndarray, alpha: np.ndarray | None, legend: Legend,
                    opts: SketchOptions) -> tuple[np.ndarray, int, np.ndarray]:
    """Each pixel's nearest legend color, the inked pixels that matched none, and the dark pencil lines.

    Parameters
    ----------
    rgb : (H, W, 3) uint8
        The picture, sRGB.
    alpha : (H, W) uint8 or None
        Its alpha; pixels under SKETCH_ALPHA_BLANK_BELOW are blank and not ink.
    legend : Legend
        The categories' sRGB colors and the blank (paper) colors.
    opts : SketchOptions
        max_color_distance (CIELAB distance, lightness scaled by lightness_weight)
        beyond which a pixel matches nothing; ink_lightness_max (CIELAB L) below which
        a pixel is pencil.

    Returns
    -------
    cat : (H, W) int16
        Index into legend.categories, BLANK (-1) for paper and unmatched pixels.
    unmatched : int
        Pixels farther than max_color_distance from every legend color (left blank).
    dark : (H, W) bool
        Pencil lines, blurred ones included.
    """
    h, w = rgb.shape[:2]
    packed = (rgb[..., 0].astype(np.uint32) << 16) | (rgb[..., 1].astype(np.uint32) << 8) | rgb[..., 2]
    unique, inverse = np.unique(packed.reshape(-1), return_inverse=True)
    u_rgb = np.stack([(unique >> 16) & 255, (unique >> 8) & 255, unique & 255], axis=-1)
    refs, ref_cat = [], []
    for k, cols in enumerate(legend.colors_srgb):
        refs += cols
        ref_cat += [k] * len(cols)
    refs += legend.blank_srgb
    ref_cat += [BLANK] * len(legend.blank_srgb)
    weight = np.array([opts.lightness_weight, 1.0, 1.0])
    u_lab = _lab(u_rgb)
    d = np.linalg.norm((u_lab[:, None, :] - _lab(np.array(refs))[None, :, :]) * weight, axis=-1)
    best = np.argmin(d, axis=1)
    u_cat = np.asarray(ref_cat, dtype=np.int16)[best]
    unmatched_u = d[np.arange(len(unique)), best] > opts.max_color_distance
    u_cat[unmatched_u] = BLANK
    cat = u_cat[inverse].reshape(h, w)
    unmatched = unmatched_u[inverse].reshape(h, w)
    dark = (u_lab[:, 0] < opts.ink_lightness_max)[inverse].reshape(h, w)
    if alpha is not None:
        transparent = alpha < SKETCH_ALPHA_BLANK_BELOW
        cat[transparent] = BLANK
        unmatched &= ~transparent
        dark &= ~transparent
    return cat, int(unmatched.sum()), dark


def mode_filter(cat: np.ndarray, n_categories: int, size: int = SKETCH_MODE_FILTER_PX) -> np.ndarray:
    """Majority of each size x size window (blank included): removes anti-aliasing specks and
    one-pixel fringes without moving stroke edges.

    Parameters
    ----------
    cat : (H, W) int16
        Category indices, BLANK (-1) for none.
    n_categories : int
        Indices run 0 .. n_categories - 1.
    size : int
        The window's side, pixels (edges repeat the nearest pixel).

    Returns
    -------
    (H, W) int16
        The most common index of each window; ties go to the lower index.
    """
    from scipy import ndimage

    votes = np.stack([ndimage.uniform_filter((cat == k).astype(np.float32), size, mode="nearest")
                      for k in range(-1, n_categories)])
    return (np.argmax(votes, axis=0) - 1).astype(np.int16)


def paint_masks(categories: list[str], masks: np.ndarray, legend: Legend | None = None) -> np.ndarray:
    """The sketch as it was understood, each category in its legend color on white.

    Parameters
    ----------
    categories : list of str
        The C channel names.
    masks : (C, H, W) bool
        Row 0 = top; a later channel paints over an earlier one.
    legend : Legend, optional
        Its first color of a category; otherwise the default legend's, or a fixed
        fallback palette.

    Returns
    -------
    (H, W, 3) uint8
        sRGB.
    """
    fallback = SKETCH_FALLBACK_PALETTE
    img = np.full(masks.shape[1:] + (3,), 255, np.uint8)
    for k, cat in enumerate(categories):
        if legend is not None and cat in legend.categories:
            color = legend.colors_srgb[legend.categories.index(cat)][0]
        else:
            color = SKETCH_DEFAULT_LEGEND.get(cat, fallback[k % len(fallback)])
        img[masks[k]] = color
    return img


def drop_outline_halos(cat: np.ndarray, dark: np.ndarray, n_categories: int) -> np.ndarray:
    """Blank out category pixels in runs under SKETCH_HALO_MAX_PX wide (a morphological opening) next to dark pencil lines.

    The gray halo of a blurred outline is not a road; a thin stroke drawn on its own
    (a 2 px road) is kept. Then drop_rims.

    Parameters
    ----------
    cat : (H, W) int16
        Category indices, BLANK (-1) for none.
    dark : (H, W) bool
        Pencil lines (classify_colors); "next to" is within SKETCH_HALO_NEAR_INK_PX pixels of them.
    n_categories : int
        Indices run 0 .. n_categories - 1.

    Returns
    -------
    (H, W) int16
        A copy with the halos and rims set to BLANK.
    """
    from scipy import ndimage

    out = cat.copy()
    square = np.ones((SKETCH_HALO_MAX_PX, SKETCH_HALO_MAX_PX), bool)
    if dark.any():
        near_ink = ndimage.binary_dilation(dark, iterations=SKETCH_HALO_NEAR_INK_PX)
        for k in range(n_categories):
            mask = cat == k
            out[mask & ~ndimage.binary_opening(mask, square) & near_ink] = BLANK
    return drop_rims(out, n_categories)


def drop_rims(cat: np.ndarray, n_categories: int, rim_px: int = SKETCH_RIM_PX) -> np.ndarray:
    """Blank out thin rims hugging another category's fill.

    A blurred outline too faint to count as ink is a mix of the pencil and the fill,
    and reads as another color (an olive-gray rim of a yellow house reads as road). A
    rim is a connected piece (8-connected) no wider than 2 * rim_px whose every pixel
    lies within rim_px + 1 of another category; a stroke drawn on its own, or wider,
    is kept.

    Parameters
    ----------
    cat : (H, W) int16
        Category indices, BLANK (-1) for none.
    n_categories : int
        Indices run 0 .. n_categories - 1.
    rim_px : int
        Half the widest rim, pixels.

    Returns
    -------
    (H, W) int16
        A copy with the rims set to BLANK.
    """
    from scipy import ndimage

    out = cat.copy()
    filled = cat != BLANK
    for k in range(n_categories):
        mask = cat == k
        if not mask.any():
            continue
        others = ndimage.binary_dilation(filled & ~mask, iterations=rim_px + 1)
        lab, n = ndimage.label(mask, structure=np.ones((3, 3)))
        if n == 0:
            continue
        idx = np.arange(1, n + 1)
        hugging = ndimage.minimum(others, lab, idx).astype(bool)
        width = ndimage.maximum(ndimage.distance_transform_cdt(np.pad(mask, 1), "chessboard")[1:-1, 1:-1], lab, idx)
        rim = np.concatenate([[False], hugging & (width <= rim_px)])
        out[rim[lab]] = BLANK
    return out
