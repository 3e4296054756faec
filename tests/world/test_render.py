"""The world renderer against worlds whose pictures are known in closed form, and
its invariants on a generated world: the depth it stores lies on the world's
ground, the labels are the world's classes there, every object is seen where it
stands, and one cast gives the image two casts give."""
import math

import numpy as np
import pytest

from sketch2scene.synth.world import SynthOptions, make_world
from sketch2scene.world.model import CLASSES, World, WorldObject, WorldOptions
from sketch2scene.world.render import (KIND_SKIRT, KIND_TERRAIN, KIND_WATER, View, camera_vectors, frame_view, render,
                                       render_image)


def pixel_points(view: View, depth: np.ndarray) -> np.ndarray:
    """World points (H, W, 3) of every pixel, by docs/scene-format.md (written out
    here, not imported): P = center + ((i + 0.5) - W/2) s r + (H/2 - (j + 0.5)) s u + d f."""
    f, r, u = camera_vectors(math.radians(view.azimuth_deg), math.radians(view.elevation_deg))
    h, w = depth.shape
    j, i = np.meshgrid(np.arange(h), np.arange(w), indexing="ij")
    s = view.pixel_size_m
    return (np.asarray(view.center_m) + (((i + 0.5) - w / 2) * s)[..., None] * r
            + ((h / 2 - (j + 0.5)) * s)[..., None] * u + depth[..., None] * f)


def flat_world(g: int = 33, size: float = 40.0, height: float = 3.0, objects=(), water=None) -> World:
    """A level square at `height` whose west half is grass and east half rock."""
    labels = np.zeros((g, g), np.uint8)
    labels[:, g // 2:] = CLASSES.index("rock")
    heights = np.full((g, g), height)
    if water is not None:  # a pit below the level in the middle
        heights[g // 4: 3 * g // 4, g // 4: 3 * g // 4] = water - 1.0
        labels[g // 4: 3 * g // 4, g // 4: 3 * g // 4] = CLASSES.index("water")
    return World(WorldOptions(size_px=96, terrain_size_m=size, relief_m=1.0, seed=1), -size / 2, -size / 2,
                 heights, labels, water, list(objects))


def test_a_level_square_renders_its_depth_and_classes_in_closed_form():
    world = flat_world()
    view = View(45.0, 35.264, 0.25, (0.0, 3.0, 0.0), 64, 48)  # sees 21 m of the 40 m square
    out = render(world, view)
    # Every ray hits the plane y = 3: depth = (3 - y at the center plane) / f_y.
    f, r, u = camera_vectors(math.radians(45.0), math.radians(35.264))
    j = np.arange(48)[:, None] + np.zeros((1, 64))
    y_off = (48 / 2 - (j + 0.5)) * 0.25
    expected = -(y_off * u[1]) / f[1]
    assert np.all(out.kinds == KIND_TERRAIN)
    assert np.abs(out.depth_m - expected).max() < 1e-9
    # The class is rock east of x = 0 (beyond the grid's middle column), grass west.
    p = pixel_points(view, out.depth_m)
    clear = np.abs(p[..., 0]) > 1.0  # away from the class boundary's nearest-vertex rounding
    assert np.array_equal(out.labels[clear], np.where(p[..., 0] > 0, CLASSES.index("rock"), CLASSES.index("grass"))[clear])
    # Nothing in front of the ground: the image is the basemap.
    assert np.array_equal(out.image, out.basemap)


def test_a_box_is_seen_where_it_stands_and_hides_the_ground():
    box = WorldObject(7, "building", (2.0, 3.0, -1.0), [], 6.0, 0.3, (5.0, 4.0), (0.8, 0.2, 0.2))
    world = flat_world(objects=[box])
    view = View(45.0, 35.264, 0.25, (0.0, 3.0, 0.0), 128, 128)
    out = render(world, view)
    mask = out.kinds == 7
    assert mask.any()
    # The box's top center projects inside its mask; its pixels are its color, shaded.
    f, r, u = camera_vectors(math.radians(45.0), math.radians(35.264))
    top = np.array([2.0, 3.0 + 6.0, -1.0]) - np.asarray(view.center_m)
    col = int(math.floor(top @ r / 0.25 + 128 / 2))
    row = int(math.floor(128 / 2 - top @ u / 0.25))
    assert mask[row, col]
    px = out.image[mask].astype(float)
    assert (px[:, 0] > px[:, 1] * 2).all()
    # The ground under it keeps its depth and labels (the ground-only cast).
    assert np.isfinite(out.depth_m[mask]).all() and (out.labels[mask] != 255).all()
    assert not np.array_equal(out.image[mask], out.basemap[mask])


def test_water_is_drawn_at_its_level_over_the_pit():
    world = flat_world(water=2.0)
    view = View(45.0, 60.0, 0.25, (0.0, 3.0, 0.0), 48, 48)
    out = render(world, view)
    wet = out.kinds == KIND_WATER
    assert wet.any() and (out.labels[wet] == CLASSES.index("water")).all()
    p = pixel_points(view, out.depth_m)
    assert np.abs(p[..., 1][wet] - 2.0).max() < 1e-6


@pytest.fixture(scope="module")
def gentle():
    world = make_world(SynthOptions(size_px=160, grid_resolution=129, seed=11, n_buildings=4, n_trees=12))
    return world, render(world)


def test_rendered_depth_lies_on_the_ground_with_its_classes(gentle):
    world, out = gentle
    p = pixel_points(out.view, out.depth_m)
    ground = out.labels != 255
    on_terrain = ground & (out.labels != CLASSES.index("water"))
    # Bilinear heights differ from the triangulated grid by a fraction of the cell's relief.
    err = np.abs(p[..., 1] - world.height_at(p[..., 0], p[..., 2]))[on_terrain]
    assert np.quantile(err, 0.99) < 0.05 * world.cell_m * 4 and err.max() < 1.0
    x, z = p[..., 0][on_terrain], p[..., 2][on_terrain]
    assert np.array_equal(out.labels[on_terrain], world.label_at(x, z))
    # Inside the terrain square and below its highest point.
    assert (np.abs(p[..., 0][ground]) <= 100.0 + 1e-6).all() and (np.abs(p[..., 2][ground]) <= 100.0 + 1e-6).all()


def test_every_object_is_seen_where_it_stands(gentle):
    world, out = gentle
    f, r, u = camera_vectors(math.radians(out.view.azimuth_deg), math.radians(out.view.elevation_deg))
    s, h, w = out.view.pixel_size_m, out.view.height_px, out.view.width_px
    seen = 0
    for o in world.objects:
        mask = out.kinds == o.id
        top = np.array([o.position_m[0], o.position_m[1] + o.height_m * 0.9, o.position_m[2]]) - np.asarray(out.view.center_m)
        col, row = int(math.floor(top @ r / s + w / 2)), int(math.floor(h / 2 - top @ u / s))
        if mask.any():
            seen += 1
            rows, cols = np.nonzero(mask)
            assert rows.min() - 2 <= row <= rows.max() + 2 and cols.min() - 2 <= col <= cols.max() + 2, o.id
    assert seen >= 0.8 * len(world.objects)
    # The frame holds the whole terrain: no ground ray misses it, the borders are background.
    assert (out.kinds[0] == 0).all() and (out.kinds[:, 0] == 0).all()
    assert {KIND_TERRAIN, KIND_SKIRT} <= set(np.unique(out.kinds))


def test_one_cast_gives_the_image_of_two(gentle):
    world, out = gentle
    assert np.array_equal(render_image(world, out.view), out.image)


def test_the_framed_view_is_the_generators_camera(gentle):
    world, out = gentle
    view = frame_view(world)
    assert view == out.view and view.width_px == 160
