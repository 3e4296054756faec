"""The rugged generator's ground: statistics of real mountain terrain, written
from first principles (slopes by finite differences, hidden ground by casting rays
back towards the camera), and its objects' placement rules."""
import math

import numpy as np
import pytest

from sketch2scene.synth.render import hidden_ground
from sketch2scene.synth.rugged import (BUILDING_MAX_SPREAD_M, RuggedOptions, make_rugged_world,
                                       rugged_sweep_cases)
from sketch2scene.synth.world import CLASSES

WATER = CLASSES.index("water")
# Four of the sweep's worlds (rugged_sweep_cases): each water kind, two azimuths.
WORLDS = [dict(seed=101, water="sea", relief_m=90.0), dict(seed=108, water="lake", relief_m=120.0, azimuth_deg=135.0),
          dict(seed=103, water="none", relief_m=110.0), dict(seed=107, water="sea", relief_m=80.0, azimuth_deg=225.0)]


@pytest.fixture(scope="module", params=range(len(WORLDS)), ids=[f"{w['water']}-{w['seed']}" for w in WORLDS])
def world(request):
    return make_rugged_world(RuggedOptions(**WORLDS[request.param]))


def slope_deg(heights: np.ndarray, cell_m: float) -> np.ndarray:
    gz, gx = np.gradient(heights, cell_m)
    return np.degrees(np.arctan(np.hypot(gx, gz)))


def slope_10m_deg(world) -> tuple[np.ndarray, np.ndarray]:
    """Slope over a 10 m baseline (central differences 5 m either side), as an
    elevation model at that spacing would give it, and the land mask, both for
    the grid's interior (G - 2k, G - 2k)."""
    k = max(1, int(round(5.0 / world.cell_m)))
    h = world.heights_m
    gx = (h[k:-k, 2 * k:] - h[k:-k, : -2 * k]) / (2 * k * world.cell_m)
    gz = (h[2 * k:, k:-k] - h[: -2 * k, k:-k]) / (2 * k * world.cell_m)
    return np.degrees(np.arctan(np.hypot(gx, gz))), (world.labels != WATER)[k:-k, k:-k]


def test_little_level_ground_and_steep_slopes(world):
    """Mountain ground at a 10 m baseline: under 10% of the land within 5 deg of
    level, median slope over 17 deg, the steepest tenth over 38 deg. (The
    gentle generator's worlds give 7-20% level, medians of 10-18 deg and a 90th
    percentile of 24-33 deg.)"""
    s10, land = slope_10m_deg(world)
    s = s10[land]
    assert (s < 5.0).mean() < 0.10, f"level share {(s < 5.0).mean():.3f}"
    assert np.median(s) > 17.0, f"median slope {np.median(s):.1f} deg"
    assert np.percentile(s, 90) > 38.0, f"90th percentile slope {np.percentile(s, 90):.1f} deg"
    cell = slope_deg(world.heights_m, world.cell_m)[world.labels != WATER]
    assert (cell < 5.0).mean() < 0.20  # and at the grid's own spacing
    assert np.ptp(world.heights_m) == pytest.approx(world.options.relief_m, rel=0.05)


def test_relief_reaches_every_tile_edge(world):
    """No flattening or taper at the borders: on each side the outermost 5 cells
    are about as steep as the 20 cells inside them, heights along the border vary
    as much as along a line 60 cells in (within a factor 2), and the border ring's
    land is as steep as the interior's within a factor 2."""
    h = world.heights_m
    s = slope_deg(h, world.cell_m)
    land = world.labels != WATER
    sides = {"south": (s, land), "north": (s[::-1], land[::-1]), "west": (s.T, land.T), "east": (s.T[::-1], land.T[::-1])}
    for name, (sl, ld) in sides.items():
        outer, inner = sl[:5][ld[:5]], sl[5:25][ld[5:25]]
        if outer.size < 0.2 * ld[:5].size:  # a sea edge: little land to measure
            continue
        assert np.median(outer) > 0.7 * np.median(inner), (name, np.median(outer), np.median(inner))
    for name, (hh, ld) in {"south": (h, land), "north": (h[::-1], land[::-1]), "west": (h.T, land.T),
                           "east": (h.T[::-1], land.T[::-1])}.items():
        if ld[0].mean() < 0.5:
            continue
        assert np.std(hh[0][ld[0]]) > 0.5 * np.std(hh[60][ld[60]]), name
    ring = np.zeros_like(land)
    ring[:5], ring[-5:], ring[:, :5], ring[:, -5:] = True, True, True, True
    assert np.median(s[ring & land]) > 0.5 * np.median(s[~ring & land])
    assert (s[ring & land] < 5.0).mean() < 0.25


def test_far_sides_of_ridges_are_hidden_at_30_degrees(world):
    """At least 15% of the ground is out of every camera ray's reach at 30 deg
    elevation (the issue's real rugged scene hid 37%); fewer at 45 deg."""
    az = world.options.azimuth_deg
    hidden_30 = hidden_ground(world, az, 30.0).mean()
    hidden_45 = hidden_ground(world, az, 45.0).mean()
    assert hidden_30 > 0.15, f"hidden {hidden_30:.3f}"
    assert hidden_45 < hidden_30


def test_hidden_ground_is_what_a_ray_towards_the_camera_meets():
    """hidden_ground on an analytic wall: a 20 m step facing away from the camera
    hides exactly the strip of ground within 20 m * cot(e) behind it."""
    from sketch2scene.synth.world import World

    opts = RuggedOptions(grid_resolution=201, terrain_size_m=200.0, azimuth_deg=0.0, relief_m=20.0)
    g = opts.grid_resolution
    z = np.linspace(-100, 100, g)
    h = np.where(z < 0.0, 20.0, 0.0)[:, None] * np.ones((1, g))  # high in the south, camera looks north
    w = World(opts, -100.0, -100.0, h, np.zeros((g, g), np.uint8), None)
    el = 30.0
    hidden = hidden_ground(w, 0.0, el)
    crest_z = z[z < 0.0].max()  # the last high row; the mesh slopes down from it to z = 0
    shadow_end = crest_z + 20.0 / math.tan(math.radians(el))  # -1 + 34.64 m
    zs_hidden = z[hidden[:, g // 2]]
    assert zs_hidden.min() == pytest.approx(0.0) and zs_hidden.max() == pytest.approx(shadow_end, abs=1.0)
    assert np.array_equal(zs_hidden, z[(z >= 0.0) & (z < shadow_end)])
    assert not hidden[z < 0.0].any()


def test_fault_scarps_are_steep_steps(world):
    """Each fault drops the ground on its normal's side by about its throw
    (measured as the median height difference either side of the scarp),
    and the scarp is steeper than 45 degrees somewhere along it."""
    faults = world.features["faults"]
    assert len(faults) == world.options.n_faults == 2
    size = world.options.terrain_size_m
    slope = slope_deg(world.heights_m, world.cell_m)
    for f in faults:
        px, pz = f["point_m"]
        nx, nz = f["normal"]
        t = np.linspace(-size, size, 4001)
        lx, lz = px - t * nz, pz + t * nx  # points on the fault line
        r = 3 * f["width_m"] + 2.0  # beyond the scarp's slope on both sides
        inside = (np.abs(lx) < size / 2 - r - 1) & (np.abs(lz) < size / 2 - r - 1)
        lx, lz, t = lx[inside], lz[inside], t[inside]
        drop = world.height_at(lx - r * nx, lz - r * nz) - world.height_at(lx + r * nx, lz + r * nz)
        expected = f["throw_m"] * (0.35 + 0.65 * np.exp(-(t / f["fade_length_m"]) ** 2))
        assert np.median(drop) > 0.5 * np.median(expected), (np.median(drop), np.median(expected))
        g = world.heights_m.shape[0] - 1
        cols = np.clip(np.rint((lx - world.x0_m) / world.cell_m), 0, g).astype(int)
        rows = np.clip(np.rint((lz - world.z0_m) / world.cell_m), 0, g).astype(int)
        assert slope[rows, cols].max() > 45.0


def test_water_kinds():
    # Seed 15's lake would spill over its basin's rim to the border if the level were not capped.
    for water, seed in (("sea", 5), ("lake", 5), ("lake", 15), ("none", 5)):
        w = make_rugged_world(RuggedOptions(seed=seed, water=water, grid_resolution=257))
        wet = w.labels == WATER
        edge = np.concatenate([wet[0], wet[-1], wet[:, 0], wet[:, -1]])
        if water == "none":
            assert w.water_level_m is None and not wet.any()
            continue
        # Water is exactly the ground below the level (the renderer's plane covers the tile).
        assert np.array_equal(wet, w.heights_m < w.water_level_m)
        if water == "sea":
            assert 0.1 < wet.mean() < 0.4 and edge.any()
        else:
            assert 0.005 < wet.mean() < 0.15 and not edge.any()
        sand = w.labels == CLASSES.index("sand")
        assert sand.any() and (w.heights_m[sand] < w.water_level_m + 1.5 + 1e-9).all()


def test_labels_follow_slope_and_height(world):
    s = slope_deg(world.heights_m, world.cell_m)
    rock = world.labels == CLASSES.index("rock")
    grass = world.labels == CLASSES.index("grass")
    snow = world.labels == CLASSES.index("snow")
    assert rock.any() and grass.any() and snow.any()
    assert s[rock].min() > 37.0 and s[grass].max() < 38.0 + 1e-6
    assert np.median(world.heights_m[snow]) > np.quantile(world.heights_m, 0.9)


def test_buildings_stand_on_gentle_ground_and_trees_on_grass(world):
    """Every building's footprint, sampled densely from its corners, spans little
    height (random footprints in the same tile span several times more)."""
    buildings = [o for o in world.objects if o.category == "building"]
    trees = [o for o in world.objects if o.category == "tree"]
    assert len(buildings) == world.options.n_buildings and len(trees) == world.options.n_trees
    u = np.linspace(0.0, 1.0, 12)
    a, b = np.meshgrid(u, u)
    a, b = a.ravel(), b.ravel()

    def spread(corners):
        c = np.asarray(corners)
        p = c[0] + a[:, None] * (c[1] - c[0]) + b[:, None] * (c[3] - c[0])  # bilinear over the rectangle
        return float(np.ptp(world.height_at(p[:, 0], p[:, 1]))), p

    spreads = []
    for o in buildings:
        sp, p = spread(o.footprint_m)
        spreads.append(sp)
        assert sp < BUILDING_MAX_SPREAD_M + 0.3, (o.id, sp)
        assert np.isin(world.label_at(p[:, 0], p[:, 1]), [CLASSES.index("grass"), CLASSES.index("sand")]).all()
        assert o.position_m[1] == pytest.approx(float(world.height_at(p[:, 0], p[:, 1]).min()), abs=0.3)
    rng = np.random.default_rng(0)
    random_spreads = []
    for o in buildings:
        dx, dz = rng.uniform(-150, 150, 2)
        random_spreads.append(spread([(x + dx, z + dz) for x, z in o.footprint_m])[0])
    assert np.median(random_spreads) > 1.5 * np.median(spreads)
    for o in trees:
        x, _, z = o.position_m
        assert world.label_at(x, z) == CLASSES.index("grass")
    if world.options.rotated_buildings:
        assert any(abs(o.yaw_rad) > 0.05 for o in buildings)


def test_axis_aligned_buildings():
    w = make_rugged_world(RuggedOptions(seed=3, water="none", grid_resolution=257, rotated_buildings=False))
    assert all(o.yaw_rad == 0.0 for o in w.objects)


def test_same_seed_same_world_and_seeds_differ():
    a = make_rugged_world(RuggedOptions(seed=7, grid_resolution=257))
    b = make_rugged_world(RuggedOptions(seed=7, grid_resolution=257))
    c = make_rugged_world(RuggedOptions(seed=8, grid_resolution=257))
    assert a.heights_m.tobytes() == b.heights_m.tobytes() and a.labels.tobytes() == b.labels.tobytes()
    assert [(o.position_m, o.footprint_m) for o in a.objects] == [(o.position_m, o.footprint_m) for o in b.objects]
    assert np.abs(a.heights_m - c.heights_m).max() > 1.0


def test_bad_options_are_refused():
    with pytest.raises(ValueError, match="water"):
        RuggedOptions(water="ocean")
    with pytest.raises(ValueError, match="n_faults"):
        RuggedOptions(n_faults=3)


def test_sweep_cases_cover_the_issue_grid():
    cases = rugged_sweep_cases()
    worlds = {(c["seed"], c["water"], c["relief_m"], c["azimuth_deg"]) for c in cases}
    assert len(worlds) >= 12
    assert {c["water"] for c in cases} == {"sea", "lake", "none"}
    assert {c["elevation_deg"] for c in cases} == {25.0, 30.0, 35.0, 45.0}
    # The issue's four kinds, and disparity with a monocular model's errors.
    assert {c["depth_kind"] for c in cases} == {"metric", "affine", "disparity", "noisy_affine", "noisy_disparity"}
    assert len(cases) == len(worlds) * 4 * 5
    for c in cases[:20]:
        RuggedOptions(**c)  # every case is a valid set of options
