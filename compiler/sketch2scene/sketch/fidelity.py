"""Layout fidelity: how well a bundle follows its sketch, per category, as the IoU
between the sketch warped to the ground and what the bundle holds there."""
from __future__ import annotations

import numpy as np

from ..bundle.model import Bundle
from ..defaults import (
    FIDELITY_BOTH_SRGB,
    FIDELITY_BUILT_SRGB,
    FIDELITY_CAPTION_INSET_PX,
    FIDELITY_CAPTION_PX,
    FIDELITY_CROP_MARGIN_CELLS,
    FIDELITY_DRAWN_SRGB,
    FIDELITY_TILE_BORDER_PX,
    FIDELITY_TILE_PX,
    FIDELITY_TREE_CROWN_M,
    SKETCH_INK_DROPPED_MIN,
    SKETCH_INK_UNBUILT_WARN,
    SKETCH_ROAD_SHARE_WARN,
)
from ..geometry.polygon import polygon_mask
from ..terrain.grid import TerrainGrid
from .warp import GroundLayout

BUILDING_EXCLUDED = ("bridge",)


def _outline_mask(outline_m: list[tuple[float, float]], grid: TerrainGrid) -> np.ndarray:
    """bool (R, R): the grid's vertices inside an [x, z] outline (meters) or on it."""
    pts = np.asarray(outline_m)
    rows, cols = grid.to_grid(pts[:, 0], pts[:, 1])
    return polygon_mask(rows, cols, (grid.resolution, grid.resolution))


def bundle_masks(bundle: Bundle, layout: GroundLayout) -> dict[str, np.ndarray]:
    """What the bundle holds on the layout's grid, per role.

    Parameters
    ----------
    bundle : Bundle
        Positions and outlines in meters, Unity frame (x east, z north).
    layout : GroundLayout
        The sketch on the ground: the G x G grid of vertices from (x0_m, z0_m),
        cell_m apart.

    Returns
    -------
    dict of str to (G, G) bool
        "water" (inside a water outline), "road" (texels whose strongest splat layer
        is a road layer), "building" (inside a prefab's footprint, bridges aside) and
        "tree" (inside a tree's crown disc, its prototype's crown radius in meters
        times its width scale, FIDELITY_TREE_CROWN_M where it gives none); row 0 = south, column 0 = west.
    """
    g = layout.resolution
    xx, zz = layout.cell_centers()
    t = bundle.terrain
    grid = TerrainGrid(layout.x0_m, layout.z0_m, layout.size_m, layout.size_m, g)
    water = np.zeros((g, g), bool)
    for body in bundle.water:
        water |= _outline_mask(body.outline_m, grid)
    buildings = np.zeros((g, g), bool)
    for p in bundle.prefabs:
        if p.category not in BUILDING_EXCLUDED and len(p.footprint_m) >= 3:
            buildings |= _outline_mask(p.footprint_m, grid)
    # Roads: texels whose strongest layer is a road layer.
    a = t.alphamap_resolution
    cols = np.clip(((xx - t.position_m[0]) / t.size_m[0] * a).astype(int), 0, a - 1)
    rows = np.clip(((zz - t.position_m[2]) / t.size_m[2] * a).astype(int), 0, a - 1)
    road_layers = [k for k, layer in enumerate(t.layers) if layer.category == "road"]
    dominant = np.argmax(t.splat, axis=-1)
    roads = np.isin(dominant[rows, cols], road_layers) if road_layers else np.zeros((g, g), bool)
    # Tree cover: crown discs of the tree instances.
    radius = {proto.id: bundle.crown_radius_m(proto.id) for proto in bundle.tree_prototypes}
    trees = np.zeros((g, g), bool)
    for tr in bundle.trees:
        r_m = radius.get(tr.prototype, FIDELITY_TREE_CROWN_M) * tr.width_scale
        c, r = (tr.position_m[0] - layout.x0_m) / layout.cell_m, (tr.position_m[2] - layout.z0_m) / layout.cell_m
        k = int(np.ceil(r_m / layout.cell_m)) + 1
        r0, r1, c0, c1 = max(int(r) - k, 0), min(int(r) + k + 1, g), max(int(c) - k, 0), min(int(c) + k + 1, g)
        if r0 >= r1 or c0 >= c1:
            continue
        rr, cc = np.mgrid[r0:r1, c0:c1]
        trees[r0:r1, c0:c1] |= (rr - r) ** 2 + (cc - c) ** 2 <= (r_m / layout.cell_m) ** 2
    return {"water": water, "road": roads, "building": buildings, "tree": trees}


def iou(a: np.ndarray, b: np.ndarray) -> float | None:
    """Intersection over union of two masks.

    Parameters
    ----------
    a, b : bool ndarray
        Masks of one shape.

    Returns
    -------
    float or None
        |a & b| / |a | b| in [0, 1]; None when both are empty.
    """
    union = int((a | b).sum())
    return None if union == 0 else float((a & b).sum() / union)


def layout_fidelity(intent: dict[str, np.ndarray], got: dict[str, np.ndarray], layout: GroundLayout) -> dict[str, dict]:
    """How closely each drawn role was built, with the areas.

    Parameters
    ----------
    intent : dict of str to (G, G) bool
        What the sketch draws per role, on the layout's grid.
    got : dict of str to (G, G) bool
        What the bundle holds there: bundle_masks(bundle, layout).
    layout : GroundLayout
        The grid; its cell_m converts cell counts to areas.

    Returns
    -------
    dict of str to dict
        For every role drawn at all: {"iou": float rounded to 4 places, "drawn_m2",
        "built_m2": areas in square meters rounded to 0.1}.
    """
    area = layout.cell_m ** 2
    out = {}
    for role, drawn in intent.items():
        if not drawn.any():
            continue
        out[role] = {"iou": round(iou(drawn, got[role]) or 0.0, 4), "drawn_m2": round(float(drawn.sum() * area), 1),
                     "built_m2": round(float(got[role].sum() * area), 1)}
    return out


def fidelity_picture(intent: dict[str, np.ndarray], got: dict[str, np.ndarray], layout: GroundLayout,
                     tile_px: int = FIDELITY_TILE_PX) -> np.ndarray:
    """One north-up tile per drawn role: drawn only (red), built only (blue), both (white) on black,
    with the IoU in the caption.

    Parameters
    ----------
    intent : dict of str to (G, G) bool
        What the sketch draws per role, row 0 = south.
    got : dict of str to (G, G) bool
        What the bundle holds there: bundle_masks(bundle, layout).
    layout : GroundLayout
        The grid, for its resolution and the shape of its seen mask.
    tile_px : int
        The side of each tile's picture, pixels; every tile is cropped to the square
        around what was drawn or built (FIDELITY_CROP_MARGIN_CELLS of margin).

    Returns
    -------
    (tile_px + C, n * (tile_px + 2 B), 3) uint8
        sRGB, the n drawn roles' tiles side by side (a caption C =
        FIDELITY_CAPTION_PX high above each, a border B = FIDELITY_TILE_BORDER_PX);
        (C, tile_px, 3) white when no role is drawn.
    """
    from PIL import Image, ImageDraw

    roles = [r for r, m in intent.items() if m.any()]
    # Crop every tile to the square around what was drawn or built, with a margin.
    anything = np.zeros(layout.seen.shape, bool)
    for role in roles:
        anything |= intent[role] | got[role]
    if anything.any():
        rows, cols = np.nonzero(anything)
        c_r, c_c = (rows.min() + rows.max()) // 2, (cols.min() + cols.max()) // 2
        half = max(rows.max() - rows.min(), cols.max() - cols.min()) // 2 + FIDELITY_CROP_MARGIN_CELLS
        g = layout.resolution
        r0, r1 = max(c_r - half, 0), min(c_r + half + 1, g)
        c0, c1 = max(c_c - half, 0), min(c_c + half + 1, g)
    else:
        r0, r1, c0, c1 = 0, layout.resolution, 0, layout.resolution
    tiles = []
    for role in roles:
        drawn, built = intent[role][r0:r1, c0:c1], got[role][r0:r1, c0:c1]
        img = np.zeros(drawn.shape + (3,), np.uint8)
        img[drawn & ~built] = FIDELITY_DRAWN_SRGB
        img[built & ~drawn] = FIDELITY_BUILT_SRGB
        img[drawn & built] = FIDELITY_BOTH_SRGB
        im = Image.fromarray(img[::-1]).resize((tile_px, tile_px), Image.Resampling.NEAREST)  # north up
        border, caption, inset = FIDELITY_TILE_BORDER_PX, FIDELITY_CAPTION_PX, FIDELITY_CAPTION_INSET_PX
        tile = Image.new("RGB", (tile_px + 2 * border, tile_px + caption), (255, 255, 255))
        tile.paste(im, (border, caption - border))
        ImageDraw.Draw(tile).text((inset, inset), f"{role}: IoU {iou(intent[role], got[role]) or 0:.2f}", fill=(0, 0, 0))
        tiles.append(np.asarray(tile))
    if not tiles:
        return np.full((FIDELITY_CAPTION_PX, tile_px, 3), 255, np.uint8)
    return np.concatenate(tiles, axis=1)


ROLE_OF_FIDELITY = {"water": "water", "road": "road", "prefab": "building", "tree": "tree"}


def drawing_fidelity(sketch, layout: GroundLayout, got: dict[str, np.ndarray], bridges_built: int,
                     invented: list[str]) -> tuple[dict, list]:
    """The bundle against the sketch as drawn, with warnings where the reading looks implausible.

    Per category: the IoU between its read pixels warped to the ground and what the
    bundle holds there, the reading's confidence and the share of the page whose
    color matched the category before any shape rule (ink); the categories the
    reading or the build dropped, and those added.

    Parameters
    ----------
    sketch : Sketch
        The read sketch (its categories, path and reading: ink_share, read_share,
        confidence, custom_legend).
    layout : GroundLayout
        The sketch on the ground: bool (G, G) masks per category and the seen cells.
    got : dict of str to (G, G) bool
        What the bundle holds per role: bundle_masks(bundle, layout).
    bridges_built : int
        The bundle's bridge decks.
    invented : list of str
        Roles the build added without a drawing; reported as added.

    Returns
    -------
    report : dict
        {"categories": {category: {ink_share, read_share, confidence and, for a
        category with a role, iou, drawn_share, built_share (shares of the seen
        cells); for a bridge, bridges_built}}, "dropped": [category], "added": [role]}.
    problems : list of Problem
        S2S-W125 (too much read as road; ink with nothing built) and S2S-W126 (a
        drawn category the bundle lacks).
    """
    from ..errors import Problem
    from .legend import category_role

    reading = sketch.reading or {}
    ink = reading.get("ink_share", {})
    read_share = reading.get("read_share", {})
    conf = reading.get("confidence", {})
    seen = max(int(layout.seen.sum()), 1)
    per: dict[str, dict] = {}
    dropped, added = [], []
    problems = []
    for cat in sketch.categories:
        role = ROLE_OF_FIDELITY.get(category_role(cat) or "")
        drawn = layout.mask(cat)
        entry = {"ink_share": round(ink.get(cat, 0.0), 4), "read_share": round(read_share.get(cat, 0.0), 4),
                 "confidence": conf.get(cat)}
        if role is not None:
            built = got[role]
            # The drawing covers the seen ground only (water and roads run on beyond it).
            entry["iou"] = round(iou(drawn, built & layout.seen) or 0.0, 4) if drawn.any() else None
            entry["drawn_share"] = round(float(drawn.sum() / seen), 4)
            entry["built_share"] = round(float((built & layout.seen).sum() / seen), 4)
            if drawn.any() and not built.any():
                dropped.append(cat)
        elif category_role(cat) == "bridge":
            n = bridges_built
            entry["bridges_built"] = n
            if drawn.any() and n == 0:
                dropped.append(cat)
        has_ink = ink.get(cat, 0.0) >= SKETCH_INK_DROPPED_MIN
        if (has_ink or reading.get("custom_legend")) and not drawn.any() and cat not in dropped:
            dropped.append(cat)  # its color is on the page (or the user's legend names it), but nothing was read
        per[cat] = entry
    for role, mask in got.items():
        drawn_any = any(layout.mask(c).any() for c in sketch.categories
                        if ROLE_OF_FIDELITY.get(category_role(c) or "") == role)
        if mask.any() and not drawn_any:
            added.append(role)
    road_cats = [c for c in sketch.categories if category_role(c) == "road"]
    road_share = sum(read_share.get(c, 0.0) for c in road_cats)
    if road_share > SKETCH_ROAD_SHARE_WARN:
        problems.append(Problem("S2S-W125", f"{100 * road_share:.0f}% of the page was read as road: paper or shading "
                                f"read as gray ink? Photograph in even light, or give the paper color as blank in a "
                                f"--legend file", file=sketch.path, actual=round(road_share, 3), expected=f"< {SKETCH_ROAD_SHARE_WARN:.3f}"))
    for cat in sketch.categories:
        if ink.get(cat, 0.0) >= SKETCH_INK_UNBUILT_WARN and per[cat].get("built_share", 1.0) == 0.0:
            problems.append(Problem("S2S-W125", f"{100 * ink[cat]:.1f}% of the page has {cat} color, but the bundle has "
                                    f"no {cat}: its strokes were read as lines or specks; fill {cat} areas solidly",
                                    file=sketch.path, actual=0.0, expected=round(ink[cat], 4)))
    for cat in dropped:
        fix = ("a deck is built only over water: check that the water under it was read (its color in the legend)"
               if category_role(cat) == "bridge" else "draw it larger or more solidly, or check its color in the legend")
        problems.append(Problem("S2S-W126", f"the sketch has {cat} ({100 * ink.get(cat, 0.0):.1f}% of the page in its "
                                f"color) but the bundle carries none; {fix}", file=sketch.path, actual=cat))
    report = {"categories": per, "dropped": dropped, "added": sorted(set(added) | set(invented))}
    return report, problems
