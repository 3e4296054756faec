"""The world built from a ground layout keeps what is drawn and invents what is not."""
import numpy as np
import pytest
from scipy import ndimage

from sketch2scene.defaults import SketchOptions
from sketch2scene.sketch.files import Sketch
from sketch2scene.sketch.warp import warp_to_ground
from sketch2scene.sketch.world import build_world, pick_style, relief_range_m, resolve_style
from sketch2scene.synth.world import CLASSES

WATER_LEVEL_M = SketchOptions().water_level_m

CATS = ["water", "road", "bridge", "building", "tree"]


def _layout(draw, opts=None, size=256):
    opts = opts or SketchOptions(view="top", grid_resolution=257)
    masks = np.zeros((len(CATS), size, size), bool)
    yy, xx = np.mgrid[0:size, 0:size]
    draw(masks, yy / size, xx / size)
    return warp_to_ground(Sketch("t.png", CATS, masks, "0" * 64), opts), opts


def river_and_road(m, y, x):
    m[0] = np.abs(y - 0.3 - 0.05 * np.sin(8 * x)) < 0.04  # a river west-east
    m[1] = np.abs(x - 0.5) < 0.015  # a road north-south, painted over the river as in a PNG
    m[0] &= ~m[1]
    m[3] = (np.abs(x - 0.7) < 0.04) & (np.abs(y - 0.6) < 0.03)  # one house
    m[3] |= (np.abs(x - 0.3) < 0.12) & (np.abs(y - 0.75) < 0.1)  # a big block
    m[4] = (x - 0.2) ** 2 + (y - 0.55) ** 2 < 0.06 ** 2


def test_water_is_carved_where_drawn_with_banks_above_it():
    layout, opts = _layout(river_and_road)
    sw = build_world(layout, opts)
    w = sw.world
    water = w.labels == CLASSES.index("water")
    drawn = layout.mask("water")
    assert (water & drawn).sum() / (water | drawn).sum() > 0.97
    assert (w.heights_m[water] < WATER_LEVEL_M).all()
    assert (w.heights_m[~water] >= WATER_LEVEL_M + 0.3).all()


def test_a_road_across_water_gets_a_bridge_and_the_river_flows_under_it():
    layout, opts = _layout(river_and_road)
    sw = build_world(layout, opts)
    bridges = [o for o in sw.world.objects if o.category == "bridge"]
    assert len(bridges) == 1
    b = bridges[0]
    length, width = b.size_m
    assert length > 12.0 and width >= 4.0 and b.position_m[1] > WATER_LEVEL_M
    # Spans north-south (along the road), centered on it.
    axis = np.array([np.cos(-b.yaw_rad), np.sin(-b.yaw_rad)])
    assert abs(axis[1]) > 0.9
    water = sw.world.labels == CLASSES.index("water")
    lab, n = ndimage.label(water)
    assert n == 1, "the river is one body: it continues under the bridge"


def test_buildings_one_per_blob_and_big_blobs_split_into_lots():
    layout, opts = _layout(river_and_road)
    sw = build_world(layout, opts)
    houses = [o for o in sw.world.objects if o.category == "building"]
    small = [o for o in houses if o.position_m[0] > 20]
    big = [o for o in houses if o.position_m[0] < 0]
    assert len(small) == 1 and len(big) >= 4
    for o in houses:
        assert max(o.size_m) <= opts.building_max_side_m
        assert opts.building_height_m[0] <= o.height_m <= opts.building_height_m[1]


def test_houses_alone_get_linking_roads_and_vegetation():
    def houses(m, y, x):
        for cx, cy in ((0.3, 0.3), (0.7, 0.35), (0.5, 0.7)):
            m[3] |= (np.abs(x - cx) < 0.03) & (np.abs(y - cy) < 0.025)
    layout, opts = _layout(houses)
    sw = build_world(layout, opts)
    assert sw.invented == ["roads", "trees"]
    road = sw.world.labels == CLASSES.index("road")
    lab, n = ndimage.label(ndimage.binary_dilation(road, iterations=2))
    assert n == 1, "one connected network"
    centers = [o.position_m for o in sw.world.objects if o.category == "building"]
    dist = ndimage.distance_transform_edt(~road) * layout.cell_m
    for x, _, z in centers:
        r, c = int(round((z - layout.z0_m) / layout.cell_m)), int(round((x - layout.x0_m) / layout.cell_m))
        assert dist[r, c] < 12.0, "every house is reached"
    trees = [o for o in sw.world.objects if o.shape == "tree"]
    assert len(trees) > 20
    for t in trees:
        r, c = int(round((t.position_m[2] - layout.z0_m) / layout.cell_m)), int(round((t.position_m[0] - layout.x0_m) / layout.cell_m))
        assert not road[r, c]


def test_drawn_trees_are_not_joined_by_invented_ones():
    layout, opts = _layout(river_and_road)
    sw = build_world(layout, opts)
    assert sw.invented == []
    drawn = layout.mask("tree")
    for t in (o for o in sw.world.objects if o.shape == "tree"):
        r, c = int(round((t.position_m[2] - layout.z0_m) / layout.cell_m)), int(round((t.position_m[0] - layout.x0_m) / layout.cell_m))
        assert drawn[r, c]


def test_same_seed_same_world_other_seed_other_relief():
    layout, opts = _layout(river_and_road)
    a, b = build_world(layout, opts), build_world(layout, opts)
    assert np.array_equal(a.world.heights_m, b.world.heights_m) and a.world.objects == b.world.objects
    opts.seed = 5
    c = build_world(layout, opts)
    assert not np.array_equal(a.world.heights_m, c.world.heights_m)


@pytest.mark.parametrize("prompt, style, ground, tree", [
    ("a snowy alpine village in winter", "snowy", "snow", "pine"),
    ("tropical beach island", "coast", "grass", "palm"),
    ("desert oasis town", "desert", "sand", "palm"),
    ("", "temperate", "grass", "tree"),
])
def test_prompt_picks_a_style(prompt, style, ground, tree):
    assert pick_style(prompt).name == style
    layout, opts = _layout(river_and_road)
    opts.prompt = prompt
    sw = build_world(layout, opts)
    labels = sw.world.labels
    dry = labels != CLASSES.index("water")
    assert np.bincount(labels[dry], minlength=len(CLASSES)).argmax() == CLASSES.index(ground)
    assert {o.category for o in sw.world.objects if o.shape == "tree"} == {tree}
    if style == "coast":
        sand = labels == CLASSES.index("sand")
        assert sand.sum() > 0.05 * labels.size


@pytest.mark.parametrize("size_m, grid, render", [(100, 257, 384), (200, 513, 768), (400, 1025, 1536), (2000, 2049, 4096)])
def test_resolutions_scale_with_the_terrain(size_m, grid, render):
    from sketch2scene.defaults import sketch_resolutions

    assert sketch_resolutions(size_m) == (grid, render)
    assert size_m / (grid - 1) <= 0.4 or grid == 2049


@pytest.mark.parametrize("prompt, style", [
    ("a coastal village", "coast"), ("houses by the sea", "coast"), ("a seaside town", "coast"),
    ("Sea-side cottages", "coast"), ("a sandy beach", "coast"), ("sand dunes", "desert"),
    ("alpine pastures", "alpine"), ("a village in the mountains", "alpine"), ("a snowy alpine village", "snowy"),
    ("a village by a river", "temperate"), ("overseas seasoned aseas", "temperate"), ("", "temperate"),
])
def test_prompt_fallback_picks_the_first_preset_naming_one_of_its_words(prompt, style):
    assert pick_style(prompt).name == style
    preset, source = resolve_style("", prompt)
    assert preset.name == style
    if prompt in ("", "overseas seasoned aseas"):
        assert source == "default"
    else:  # the source names the word that chose the preset
        word = source.removeprefix("prompt word ").strip("'")
        assert word in prompt.lower().replace("-", " ").split() and word in (preset.name, *preset.synonyms)


def test_style_wins_over_the_prompt_and_unknown_styles_are_an_error_listing_the_presets():
    from sketch2scene.defaults import STYLE_NAMES
    from sketch2scene.errors import S2SError

    assert resolve_style("desert", "houses by the sea") == (resolve_style("desert", "")[0], "--style")
    assert resolve_style(" Coast", "")[0].name == "coast"
    for bad in ("beach", "lunar"):
        with pytest.raises(S2SError) as err:
            resolve_style(bad, "")
        problem = err.value.problems[0]
        assert problem.code == "S2S-E180" and all(name in problem.message for name in STYLE_NAMES)
    assert "--style coast" in str(pytest.raises(S2SError, resolve_style, "beach", "").value.problems[0].message)


def test_relief_range_grows_with_the_side_and_its_share_falls_within_bounds():
    style = pick_style("")
    sizes = [10.0, 50.0, 100.0, 200.0, 500.0, 1000.0, 2000.0]
    ranges = [relief_range_m(style, s) for s in sizes]
    assert all(b > a for a, b in zip(ranges, ranges[1:]))
    assert relief_range_m(style, 200.0) == style.relief_m
    assert relief_range_m(style, 2000.0) == pytest.approx(style.relief_m * 10 ** 0.6)
    shares = [r / s for r, s in zip(ranges, sizes)]
    assert all(b < a for a, b in zip(shares[2:], shares[3:]))  # a 2 km map is flatter, relatively, than a 200 m one
    assert max(shares) <= 1.5 * style.relief_m / 200.0 + 1e-12  # a 50 m map is no cliff
    assert relief_range_m(style, 500.0, 2.0) == 2 * relief_range_m(style, 500.0)


def _hills(m, y, x):
    m[3] = (np.abs(x - 0.5) < 0.03) & (np.abs(y - 0.5) < 0.03)  # one house, no water


def _land_range(world) -> float:
    return float(np.ptp(world.heights_m))


def test_relief_of_the_built_world_follows_the_size_and_the_multiplier():
    small = build_world(*_layout(_hills, SketchOptions(view="top", grid_resolution=129, terrain_size_m=100.0), 128))
    large = build_world(*_layout(_hills, SketchOptions(view="top", grid_resolution=129, terrain_size_m=1000.0), 128))
    # The same noise on both grids: the ranges are in the rule's ratio (lots level a little).
    assert _land_range(large.world) / _land_range(small.world) == pytest.approx(10 ** 0.6, rel=0.1)
    layout, opts = _layout(river_and_road)
    base = build_world(layout, opts)
    opts.relief = 2.0
    steep = build_world(layout, opts)
    assert _land_range(steep.world) / _land_range(base.world) == pytest.approx(2.0, rel=0.15)
    for relief in (0.0, 5.0):
        opts.relief = relief
        w = build_world(layout, opts).world
        water = w.labels == CLASSES.index("water")
        assert (w.heights_m[water] < WATER_LEVEL_M).all() and (w.heights_m[~water] >= WATER_LEVEL_M + 0.3).all()


def _coast_sketch(size=256):
    """An iso drawing: a sea along its bottom (touching three borders), a river from
    the top border into it, a road out of the right border, a lake inside."""
    from PIL import Image, ImageDraw

    s = size
    layers = [Image.new("1", (s, s)) for _ in CATS]
    draw = [ImageDraw.Draw(im) for im in layers]
    draw[0].polygon([(0, 0.72 * s), (0.4 * s, 0.66 * s), (s, 0.75 * s), (s, s), (0, s)], fill=1)
    draw[0].line([(0.3 * s, 0), (0.35 * s, 0.3 * s), (0.3 * s, 0.68 * s)], fill=1, width=int(0.05 * s))
    draw[0].ellipse([0.7 * s, 0.15 * s, 0.85 * s, 0.25 * s], fill=1)
    draw[1].line([(0.6 * s, 0.5 * s), (s, 0.45 * s)], fill=1, width=int(0.04 * s))
    draw[3].rectangle([0.5 * s, 0.35 * s, 0.56 * s, 0.4 * s], fill=1)
    return Sketch("coast.png", CATS, np.stack([np.asarray(im, bool) for im in layers]), "0" * 64)


def _edge_ring(a: np.ndarray) -> np.ndarray:
    return np.concatenate([a[0], a[-1], a[:, 0], a[:, -1]])


def test_sea_river_and_road_leaving_an_iso_drawing_run_on_to_the_terrain_edges():
    from sketch2scene.sketch.build import sketch_world

    layout, built = sketch_world(_coast_sketch(), SketchOptions(grid_resolution=257))
    w, seen = built.world, layout.seen
    water = w.labels == CLASSES.index("water")
    assert 0.2 < seen.mean() < 0.6  # the terrain holds the view's footprint with ground around it
    lab, _ = ndimage.label(water)
    bodies = {k: int((lab == k).sum()) for k in np.unique(lab[water])}
    sea = lab == max(bodies, key=bodies.get)
    # The sea (the river flows into it) reaches the terrain's edges, at its level.
    assert _edge_ring(sea).mean() > 0.2 and (_edge_ring(w.heights_m)[_edge_ring(sea)] < WATER_LEVEL_M).all()
    # No wall where the drawing ends: sea cells at the view's edge have sea beyond
    # them, as deep (the bed is level across the edge).
    inner = ndimage.binary_erosion(sea | ~seen, np.ones((5, 5)))  # not where its shore meets the view's edge
    edge = seen & ndimage.binary_dilation(~seen) & sea & inner
    beyond = ndimage.binary_dilation(edge) & ~seen
    assert edge.sum() > 50 and sea[beyond].all()
    h = w.heights_m
    steps = [np.abs(h[:-1] - h[1:])[(edge[:-1] & beyond[1:]) | (beyond[:-1] & edge[1:])],
             np.abs(h[:, :-1] - h[:, 1:])[(edge[:, :-1] & beyond[:, 1:]) | (beyond[:, :-1] & edge[:, 1:])]]
    # At most the bed's own slope near a shore (2.6 m over 8 m: 0.38 m a cell); a
    # wall is the 1 m from the bed to the shore and the bank above it.
    assert max(float(s.max()) for s in steps if s.size) < 0.5
    # Its shores beyond the view rise as gently as the drawn ones.
    gz, gx = np.gradient(h, layout.cell_m)
    slope = np.hypot(gx, gz)
    shore = ~water & (ndimage.distance_transform_edt(~water) * layout.cell_m <= 10.0)
    assert slope[shore & ~seen].max() <= 1.2 * slope[shore & seen].max() + 0.5
    # The river runs on out of the top of the drawing to the terrain's edge (the lake,
    # inside the drawing, stays where it is drawn).
    xx, zz = layout.cell_centers()
    _, rows, _ = layout.camera.project(np.stack([xx, np.full_like(xx, WATER_LEVEL_M), zz], axis=-1))
    river_out = water & (rows < -1)  # beyond the drawing's top edge
    assert _edge_ring(river_out).any() and river_out.sum() < 0.02 * river_out.size  # a river, not a fan
    lake = ndimage.label(water & seen)[0]
    assert any(not (ndimage.binary_dilation(lake == k) & ~seen).any() for k in range(1, lake.max() + 1))
    road = w.labels == CLASSES.index("road")
    assert (road & ~seen).any() and _edge_ring(road | water).any()


def test_a_map_padded_to_a_square_continues_its_strokes_into_the_padding():
    opts = SketchOptions(view="top", grid_resolution=129)
    masks = np.zeros((len(CATS), 64, 128), bool)  # twice as wide as high: padded north and south
    masks[0, :, 60:70] = True  # a river north-south, touching both borders
    masks[3, 20:26, 20:26] = True
    layout = warp_to_ground(Sketch("t.png", CATS, masks, "0" * 64), opts)
    assert not layout.seen.all()
    water = build_world(layout, opts).world.labels == CLASSES.index("water")
    assert water[0].any() and water[-1].any()  # south and north edges
    assert not water[:, :40].any()


def test_the_first_warp_passes_on_every_kth_vertex_see_what_the_full_grid_sees_there():
    from dataclasses import replace

    from sketch2scene.sketch.world import refine_heights, relief_pass_step

    assert [relief_pass_step(g) for g in (257, 513, 1025, 2049, 200)] == [1, 2, 4, 8, 1]
    opts = SketchOptions(grid_resolution=513)
    sketch = _coast_sketch()
    coarse_opts = replace(opts, grid_resolution=257)
    flat = warp_to_ground(sketch, coarse_opts, water_level_m=WATER_LEVEL_M)
    heights = build_world(flat, coarse_opts).world.heights_m  # any relief of the coarse grid
    coarse = warp_to_ground(sketch, coarse_opts, heights, WATER_LEVEL_M)
    full = warp_to_ground(sketch, opts, refine_heights(heights, 2), WATER_LEVEL_M)
    assert np.array_equal(refine_heights(heights, 2)[::2, ::2], heights)
    assert (coarse.masks != full.masks[:, ::2, ::2]).sum() <= 4  # a pixel center exactly between two: float ulps
    assert (coarse.seen != full.seen[::2, ::2]).sum() <= 4
