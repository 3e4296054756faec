"""The box fit's fused loss against the numpy coverage it replaces, and the tree
estimate against trees ray-cast with trimesh."""
import numpy as np
import pytest


def test_coverage_error_matches_the_soft_coverage_it_fuses():
    from sketch2scene.objects.footprint import _coverage_error, _soft_coverage

    rng = np.random.default_rng(4)
    hull = np.array([[0.0, 0.0], [10.0, 1.0], [12.0, 8.0], [3.0, 11.0], [-1.0, 6.0]])  # counter-clockwise
    px, py = rng.uniform(-5, 15, 500), rng.uniform(-5, 15, 500)
    target, weight = (rng.random(500) > 0.5).astype(float), rng.random(500)
    want = float(np.sum(weight * (_soft_coverage(hull, px, py, 0.6) - target) ** 2))
    assert np.isclose(_coverage_error(hull, px, py, 0.6, weight, target), want, rtol=1e-12)


def test_fits_on_an_instance_window_equal_the_fits_on_the_whole_image(small_scene):
    """The objects stage fits each instance on its window of the image
    (Instance.window, window_margin_px): same estimates as on the whole image, also
    for masks whose window is clipped by the image's edges."""
    from sketch2scene.objects.footprint import estimate_tree, fit_box, window_margin_px
    from sketch2scene.pipeline import compile_folder
    from sketch2scene.scene.loader import load_scene
    from sketch2scene.scene.objects_loader import Instance
    from sketch2scene.terrain.compile import ground_sampler

    scene = load_scene(small_scene)
    terrain = compile_folder(small_scene).terrain
    ground, depth, cam, image = ground_sampler(terrain.grid, terrain.heights_m), terrain.depth_m, scene.camera, scene.reference
    union = np.zeros(depth.shape, bool)
    for inst in scene.instances:
        union |= inst.mask
    buildings = [i for i in scene.instances if i.category == "building"]
    trees = [i for i in scene.instances if i.category == "tree"]
    assert buildings and trees
    # The same masks moved into the image's corners, so that their windows are clipped.
    h, w = depth.shape
    moved = []
    for inst, (r, c) in zip(buildings[:1] + trees[:1], [(h - buildings[0].crop.shape[0], 0), (0, w - trees[0].crop.shape[1])]):
        full = np.zeros((h, w), bool)
        full[r : r + inst.crop.shape[0], c : c + inst.crop.shape[1]] = inst.crop
        moved.append(Instance.from_mask(inst.id + "-moved", inst.category, full, 1.0, None))
    checked_clipped = 0
    for inst in buildings + trees + moved:
        mask, (r0, c0) = inst.window(window_margin_px(*inst.crop.shape))
        rows, cols = slice(r0, r0 + mask.shape[0]), slice(c0, c0 + mask.shape[1])
        checked_clipped += r0 == 0 or c0 == 0 or rows.stop == h or cols.stop == w
        full = inst.mask
        if inst.category == "building":
            whole = fit_box(full, union & ~full, depth, cam, ground, image)
            windowed = fit_box(mask, union[rows, cols] & ~mask, depth[rows, cols], cam, ground, image[rows, cols], (r0, c0))
        else:
            whole = estimate_tree(full, depth, cam, ground)
            windowed = estimate_tree(mask, depth[rows, cols], cam, ground, (r0, c0))
        assert windowed == whole, inst.id
    assert checked_clipped >= 2


def test_compiled_hull_is_the_monotone_chain_of_planar_convex_hull():
    from sketch2scene.geometry.planar import convex_hull
    from sketch2scene.objects.footprint import _hull_into
    from numba import njit

    hull_of = njit(lambda xs, ys, n, out: _hull_into(xs, ys, n, out))
    rng = np.random.default_rng(7)
    for trial in range(300):
        n = (8, 4)[trial % 2]
        pts = rng.normal(size=(n, 2)) * 10
        if trial % 3 == 0:  # duplicates and collinear points, which the pop rule decides
            pts[1] = pts[0]
            pts[2] = (pts[3] + pts[4 % n]) / 2 if n > 4 else pts[2]
        if trial % 5 == 0:
            pts = np.round(pts)
        out = np.empty((2 * n, 2))
        m = hull_of(np.ascontiguousarray(pts[:, 0]), np.ascontiguousarray(pts[:, 1]), n, out)
        want = convex_hull(pts)
        assert np.array_equal(out[:m], want.reshape(-1, 2)), trial


def test_ground_sampler_is_bilinear_and_clamped_like_map_coordinates():
    from scipy import ndimage

    from sketch2scene.terrain.compile import ground_sampler
    from sketch2scene.terrain.grid import TerrainGrid

    rng = np.random.default_rng(8)
    heights = rng.random((33, 33)) * 50
    grid = TerrainGrid(x0_m=-10.0, z0_m=5.0, size_x_m=64.0, size_z_m=48.0, resolution=33)
    x, z = rng.uniform(-20, 60, 2000), rng.uniform(0, 60, 2000)  # some outside the grid
    x[:3], z[:3] = [-10.0, 54.0, 20.0], [5.0, 53.0, 53.0]  # corners and the far edge exactly
    cols = np.clip((x + 10.0) / 64.0 * 32, 0, 32)
    rows = np.clip((z - 5.0) / 48.0 * 32, 0, 32)
    want = ndimage.map_coordinates(heights, [rows, cols], order=1, mode="nearest")
    assert np.allclose(ground_sampler(grid, heights)(x, z), want, rtol=0, atol=1e-12)


def _render_tree_mask(cam, base, trunk_radius_m: float, height_m: float, crown_radius_m: float):
    """Instance mask (H, W) of a trunk + cone crown standing at `base` on level ground
    y = 0, by trimesh ray casting through each pixel center (an oracle that shares
    nothing with estimate_tree), and the ground's depth (H, W) with the tree removed."""
    import trimesh

    trunk_h = 0.35 * height_m
    trunk = trimesh.creation.cylinder(radius=trunk_radius_m, height=trunk_h, sections=16)
    crown = trimesh.creation.cone(radius=crown_radius_m, height=height_m - trunk_h, sections=24)
    crown.apply_translation((0, 0, trunk_h / 2))
    tree = trimesh.util.concatenate([trunk, crown])
    tree.apply_translation((0, 0, trunk_h / 2))
    tree.apply_transform(trimesh.transformations.rotation_matrix(-np.pi / 2, [1, 0, 0]))  # z-up -> y-up
    tree.apply_translation(base)
    rows, cols = np.mgrid[0:cam.height_px, 0:cam.width_px]
    origins = cam.unproject(cols.ravel(), rows.ravel(), np.full(rows.size, -500.0))
    hit = tree.ray.intersects_any(origins, np.tile(cam.forward, (len(origins), 1)))
    # Level ground y = 0: origin.y + t * f.y = 0, depth = t - 500.
    depth = (-origins[:, 1] / cam.forward[1] - 500.0).reshape(rows.shape)
    return hit.reshape(rows.shape), depth


@pytest.mark.parametrize("elevation_deg", [25.0, 45.0])
def test_tree_foot_is_where_the_ray_through_the_masks_lower_edge_meets_the_ground(elevation_deg):
    from sketch2scene.geometry.camera import OrthoCamera
    from sketch2scene.objects.footprint import estimate_tree
    from sketch2scene.terrain.compile import ground_sampler
    from sketch2scene.terrain.grid import TerrainGrid

    cam = OrthoCamera(np.radians(45.0), np.radians(elevation_deg), 0.5, (0.0, 0.0, 0.0), 96, 96)
    grid = TerrainGrid(x0_m=-60.0, z0_m=-60.0, size_x_m=120.0, size_z_m=120.0, resolution=33)
    ground = ground_sampler(grid, np.zeros((33, 33)))
    rng = np.random.default_rng(4)
    errors = []
    for _ in range(8):
        base = (rng.uniform(-3, 3), 0.0, rng.uniform(-3, 3))
        mask, depth = _render_tree_mask(cam, base, 0.35, 10.0, 2.7)
        est = estimate_tree(mask, depth, cam, ground)
        errors.append(np.hypot(est.base_m[0] - base[0], est.base_m[2] - base[2]))
        assert est.trunk_gap_rows is not None  # a trunk of 0.7 m is seen at 0.5 m pixels
    # Pixel centers leave the foot within half a row (s / sin e / 2 on the ground) and
    # half a column; the trunk's front is its radius nearer. The ground pixel below the
    # mask, a whole row nearer, missed by about s / sin(e) / 2 on average.
    s, e = cam.pixel_size_m, cam.elevation_rad
    assert max(errors) <= 0.5 * s / np.sin(e) + 0.35 + 0.5 * s, errors
    assert np.mean(errors) < 0.5, errors


def test_tree_whose_trunk_the_mask_missed_takes_its_foot_from_the_seen_trunks_ratio():
    from sketch2scene.geometry.camera import OrthoCamera
    from sketch2scene.objects.footprint import estimate_tree
    from sketch2scene.terrain.compile import ground_sampler
    from sketch2scene.terrain.grid import TerrainGrid

    cam = OrthoCamera(np.radians(45.0), np.radians(30.0), 0.5, (0.0, 0.0, 0.0), 96, 96)
    grid = TerrainGrid(x0_m=-60.0, z0_m=-60.0, size_x_m=120.0, size_z_m=120.0, resolution=33)
    ground = ground_sampler(grid, np.zeros((33, 33)))
    seen, _ = _render_tree_mask(cam, (0.0, 0.0, 0.0), 0.35, 10.0, 2.7)
    base = (0.6, 0.0, -0.4)
    mask, depth = _render_tree_mask(cam, base, 0.35, 10.0, 2.7)
    first = estimate_tree(seen, depth, cam, ground)
    ratio = first.foot_below_top_rows / first.crown_rows
    # The same tree with its trunk lost (a sub-pixel trunk the segmentation dropped).
    widths = mask.sum(axis=1)
    crown_bottom = np.flatnonzero(widths >= 0.5 * widths.max()).max()
    crown_only = mask & (np.arange(mask.shape[0]) <= crown_bottom)[:, None]
    alone = estimate_tree(crown_only, depth, cam, ground)
    helped = estimate_tree(crown_only, depth, cam, ground, foot_ratio=ratio)
    err = lambda e: float(np.hypot(e.base_m[0] - base[0], e.base_m[2] - base[2]))
    assert alone.trunk_gap_rows is None
    assert err(alone) > 2.0  # the crown's edge ray lands behind the trunk
    assert err(helped) < 0.6, (err(alone), err(helped))


def test_missed_trunk_is_capped_where_the_seen_trunks_are_longer_than_its_own():
    """At a steep view a wide crown hides all but a fraction of a row of a short
    trunk; the ratio of a tree whose trunk shows puts the short one's foot too far
    down, the cap on a missed trunk's rows keeps it within the row below the mask."""
    from sketch2scene.geometry.camera import OrthoCamera
    from sketch2scene.objects.footprint import estimate_tree
    from sketch2scene.terrain.compile import ground_sampler
    from sketch2scene.terrain.grid import TerrainGrid

    cam = OrthoCamera(np.radians(45.0), np.radians(45.0), 0.5, (0.0, 0.0, 0.0), 96, 96)
    grid = TerrainGrid(x0_m=-60.0, z0_m=-60.0, size_x_m=120.0, size_z_m=120.0, resolution=33)
    ground = ground_sampler(grid, np.zeros((33, 33)))
    seen, depth = _render_tree_mask(cam, (0.0, 0.0, 0.0), 0.35, 10.0, 2.0)
    first = estimate_tree(seen, depth, cam, ground)
    assert first.trunk_gap_rows is not None and first.trunk_gap_rows >= 2
    ratio = first.foot_below_top_rows / first.crown_rows
    base = (0.6, 0.0, -0.4)
    mask, depth = _render_tree_mask(cam, base, 0.35, 10.0, 3.3)  # the crown's rim 0.1 m above the trunk's top
    widths = mask.sum(axis=1)
    crown_only = mask & (np.arange(mask.shape[0]) <= np.flatnonzero(widths >= 0.5 * widths.max()).max())[:, None]
    err = lambda e: float(np.hypot(e.base_m[0] - base[0], e.base_m[2] - base[2]))
    uncapped = estimate_tree(crown_only, depth, cam, ground, foot_ratio=ratio)
    capped = estimate_tree(crown_only, depth, cam, ground, foot_ratio=ratio, missed_trunk_max_rows=0.5)
    assert uncapped.trunk_gap_rows is None
    s, e = cam.pixel_size_m, cam.elevation_rad
    assert err(uncapped) > 0.5 * s / np.sin(e) + 0.35 + 0.5 * s, err(uncapped)
    assert err(capped) <= 0.5 * s / np.sin(e) + 0.35 + 0.5 * s, (err(uncapped), err(capped))
    # A trunk the mask does show is not capped.
    assert estimate_tree(seen, depth, cam, ground, foot_ratio=ratio, missed_trunk_max_rows=0.0).base_m == \
        estimate_tree(seen, depth, cam, ground, foot_ratio=ratio).base_m


def test_tree_whose_foot_another_object_hides_takes_it_from_the_seen_trees_height():
    from sketch2scene.geometry.camera import OrthoCamera
    from sketch2scene.objects.footprint import estimate_tree
    from sketch2scene.terrain.compile import ground_sampler
    from sketch2scene.terrain.grid import TerrainGrid

    cam = OrthoCamera(np.radians(45.0), np.radians(30.0), 0.5, (0.0, 0.0, 0.0), 96, 96)
    grid = TerrainGrid(x0_m=-60.0, z0_m=-60.0, size_x_m=120.0, size_z_m=120.0, resolution=33)
    ground = ground_sampler(grid, np.zeros((33, 33)))
    seen, depth0 = _render_tree_mask(cam, (0.0, 0.0, 0.0), 0.35, 10.0, 2.7)
    rows_to_foot = estimate_tree(seen, depth0, cam, ground).foot_below_top_rows
    base = (-0.5, 0.0, 0.8)
    mask, depth = _render_tree_mask(cam, base, 0.35, 10.0, 2.7)
    # A hedge in front hides the lower 40% of the tree; the basemap keeps the ground.
    rows = np.flatnonzero(mask.any(axis=1))
    cut = mask & (np.arange(mask.shape[0]) < rows[0] + int(0.6 * len(rows)))[:, None]
    err = lambda e: float(np.hypot(e.base_m[0] - base[0], e.base_m[2] - base[2]))
    alone = estimate_tree(cut, depth, cam, ground)
    helped = estimate_tree(cut, depth, cam, ground, foot_below_top_rows=rows_to_foot)
    assert err(alone) > 3.0
    # Both trees' tops are read to a row: the foot to a row's ground, s / sin(e).
    assert err(helped) < cam.pixel_size_m / np.sin(cam.elevation_rad) + 0.35, (err(alone), err(helped))
    assert helped.height_m == pytest.approx(10.0, rel=0.1)


def _cliff_scene(cam, drop_m: float):
    """A plateau y = 0 nearer the camera than a vertical cliff through the image's
    center line (u = 0, u the distance along the camera's horizontal forward
    direction), with low ground y = -drop_m beyond it: the basemap depth (H, W) of
    each pixel's ray by its own intersection with the three faces, and (x, z) -> y."""
    rows, cols = np.mgrid[0:cam.height_px, 0:cam.width_px]
    o = cam.unproject(cols.ravel(), rows.ravel(), np.zeros(rows.size))
    f, h = cam.forward, cam.horizontal[[0, 2]] / np.linalg.norm(cam.horizontal[[0, 2]])
    u0, fu = o[:, [0, 2]] @ h, f[[0, 2]] @ h
    t_plateau = -o[:, 1] / f[1]
    t_cliff = -u0 / fu
    y_cliff = o[:, 1] + t_cliff * f[1]
    t_low = (-drop_m - o[:, 1]) / f[1]
    depth = np.where(u0 + t_plateau * fu < 0, t_plateau, np.where((y_cliff <= 0) & (y_cliff >= -drop_m), t_cliff, t_low))

    def height(x, z):
        return np.where(np.stack([x, z], axis=-1) @ h < 0, 0.0, -drop_m)

    return depth.reshape(rows.shape), height


def _render_tree_over(cam, depth, base, trunk_radius_m: float, height_m: float, crown_radius_m: float):
    """Mask (H, W) of a trunk + cone crown at `base`, where its nearest hit along each
    pixel's ray (trimesh) is nearer than the ground's depth: the ground in front
    hides its lower part."""
    import trimesh

    trunk_h = 0.35 * height_m
    trunk = trimesh.creation.cylinder(radius=trunk_radius_m, height=trunk_h, sections=16)
    crown = trimesh.creation.cone(radius=crown_radius_m, height=height_m - trunk_h, sections=24)
    crown.apply_translation((0, 0, trunk_h / 2))
    tree = trimesh.util.concatenate([trunk, crown])
    tree.apply_translation((0, 0, trunk_h / 2))
    tree.apply_transform(trimesh.transformations.rotation_matrix(-np.pi / 2, [1, 0, 0]))
    tree.apply_translation(base)
    return _seen_over(cam, depth, tree)


def _seen_over(cam, depth, mesh):
    """Mask (H, W) of a trimesh mesh's pixels where its nearest hit along each pixel's
    ray is nearer than the ground's depth (H, W)."""
    rows, cols = np.mgrid[0:cam.height_px, 0:cam.width_px]
    origins = cam.unproject(cols.ravel(), rows.ravel(), np.full(rows.size, -500.0))
    loc, ray, _ = mesh.ray.intersects_location(origins, np.tile(cam.forward, (len(origins), 1)))
    t = np.full(rows.size, np.inf)
    np.minimum.at(t, ray, (loc - origins[ray]) @ cam.forward - 500.0)
    return (t < depth.ravel()).reshape(rows.shape)


@pytest.mark.parametrize("elevation_deg", [25.0, 35.0])
def test_tree_whose_foot_row_meets_the_grounds_occlusion_edge_stands_on_the_far_side(elevation_deg):
    """A tree on low ground just beyond a cliff's crest, its foot seen right above the
    crest line: the basemap row below the mask is the plateau in front, many meters
    nearer. The foot is on the surface seen behind the trunk, not on the crest."""
    from sketch2scene.geometry.camera import OrthoCamera
    from sketch2scene.objects.footprint import estimate_tree
    from sketch2scene.terrain.compile import ground_sampler
    from sketch2scene.terrain.grid import TerrainGrid

    cam = OrthoCamera(np.radians(45.0), np.radians(elevation_deg), 0.5, (0.0, 0.0, 0.0), 96, 96)
    drop = 6.0
    depth, height = _cliff_scene(cam, drop)
    grid = TerrainGrid(x0_m=-60.0, z0_m=-60.0, size_x_m=120.0, size_z_m=120.0, resolution=241)
    xs, zs = np.meshgrid(np.linspace(-60, 60, 241), np.linspace(-60, 60, 241))
    ground = ground_sampler(grid, height(xs, zs))
    s, e = cam.pixel_size_m, cam.elevation_rad
    h = cam.horizontal[[0, 2]] / np.linalg.norm(cam.horizontal[[0, 2]])
    side = np.array([-h[1], h[0]])
    rng = np.random.default_rng(11)
    errors = []
    for _ in range(6):
        # Beyond the strip the crest hides (drop / tan e), the trunk's front seen less
        # than half a row above the crest line (image row 47.5: between the centers of
        # the rows the low ground and the plateau show).
        # Its axis on a column's center, where the trunk's outline reaches lowest.
        u = drop / np.tan(e) + 0.35 + rng.uniform(0.1, 0.7) * 0.5 * s / np.sin(e)
        xz = u * h + (rng.integers(-8, 8) + 0.5) * s * side
        base = (xz[0], -drop, xz[1])
        mask = _render_tree_over(cam, depth, base, 0.35, 9.0, 2.5)
        rows = np.flatnonzero(mask.any(axis=1))
        col = int(np.median(np.nonzero(mask[rows[-1]])[0]))
        assert depth[rows[-1], col] - depth[rows[-1] + 1, col] > drop  # the edge is right below the mask
        est = estimate_tree(mask, depth, cam, ground)
        errors.append(float(np.hypot(est.base_m[0] - base[0], est.base_m[2] - base[2])))
        assert est.base_m[1] == pytest.approx(-drop)
    assert max(errors) <= s / np.sin(e) + 0.35 + 0.5 * s, errors


def _crest_scene(elevation_deg: float):
    """The cliff scene of the crest tests: (camera, drop m, depth (H, W), depth of the
    low ground without the plateau (H, W), ground sampler, low ground's sampler,
    unit horizontal view direction (2,) in x, z, its perpendicular (2,))."""
    from sketch2scene.geometry.camera import OrthoCamera
    from sketch2scene.terrain.compile import ground_sampler
    from sketch2scene.terrain.grid import TerrainGrid

    cam = OrthoCamera(np.radians(45.0), np.radians(elevation_deg), 0.5, (0.0, 0.0, 0.0), 96, 96)
    drop = 6.0
    depth, height = _cliff_scene(cam, drop)
    rows, cols = np.mgrid[0:cam.height_px, 0:cam.width_px]
    o = cam.unproject(cols.ravel(), rows.ravel(), np.zeros(rows.size))
    open_depth = ((-drop - o[:, 1]) / cam.forward[1]).reshape(rows.shape)
    grid = TerrainGrid(x0_m=-60.0, z0_m=-60.0, size_x_m=120.0, size_z_m=120.0, resolution=241)
    xs, zs = np.meshgrid(np.linspace(-60, 60, 241), np.linspace(-60, 60, 241))
    ground = ground_sampler(grid, height(xs, zs))
    low = ground_sampler(grid, np.full((241, 241), -drop))
    h = cam.horizontal[[0, 2]] / np.linalg.norm(cam.horizontal[[0, 2]])
    return cam, drop, depth, open_depth, ground, low, h, np.array([-h[1], h[0]])


def _base_error(est, base) -> float:
    return float(np.hypot(est.base_m[0] - base[0], est.base_m[2] - base[2]))


@pytest.mark.parametrize("elevation_deg", [25.0, 35.0])
def test_tree_whose_trunk_the_crest_cuts_stands_behind_the_crest(elevation_deg):
    """A tree on low ground in the strip a cliff's crest hides: its trunk is seen down
    to the crest line, its foot is not. With the foot-to-crown ratio of a seen trunk
    (the same tree in the open: the same crown to the pixel), the foot goes on behind
    the crest, on the low ground's surface seen above the crest extended by its own
    step, to where the open tree's foot is; without it, it sits at the crest line."""
    from sketch2scene.objects.footprint import estimate_tree

    cam, drop, depth, open_depth, ground, low, h, side = _crest_scene(elevation_deg)
    s, e = cam.pixel_size_m, cam.elevation_rad
    rng = np.random.default_rng(12)
    err = _base_error
    for _ in range(6):
        # The crest hides the low ground's first drop / tan e; the lowest 0.6-1.2 m of
        # the trunk are behind it.
        u = drop / np.tan(e) - rng.uniform(0.6, 1.2) / np.tan(e)
        xz = u * h + (rng.integers(-8, 8) + 0.5) * s * side
        base = (xz[0], -drop, xz[1])
        mask = _render_tree_over(cam, depth, base, 0.35, 9.0, 2.5)
        bottom = np.flatnonzero(mask.any(axis=1))[-1]
        col = int(np.median(np.nonzero(mask[bottom])[0]))
        assert depth[bottom, col] - depth[bottom + 1, col] > drop  # the trunk is cut by the crest line
        seen = estimate_tree(_render_tree_over(cam, open_depth, base, 0.35, 9.0, 2.5), open_depth, cam, low)
        assert seen.trunk_gap_rows is not None and err(seen, base) <= s / np.sin(e) + 0.35 + 0.5 * s
        alone = estimate_tree(mask, depth, cam, ground)
        helped = estimate_tree(mask, depth, cam, ground, foot_ratio=seen.foot_below_top_rows / seen.crown_rows)
        assert alone.trunk_gap_rows is not None
        assert np.hypot(alone.base_m[0] - seen.base_m[0], alone.base_m[2] - seen.base_m[2]) > 0.5 * s / np.sin(e)
        assert helped.base_m[1] == pytest.approx(-drop)
        assert np.hypot(helped.base_m[0] - seen.base_m[0], helped.base_m[2] - seen.base_m[2]) < 0.05


@pytest.mark.parametrize("elevation_deg", [25.0, 35.0])
def test_tree_whose_missed_trunk_the_crest_hides_stands_behind_the_crest(elevation_deg):
    """A tree on low ground in the strip a cliff's crest hides, its trunk too thin for
    the mask: the crown ends above the crest line. With the foot-to-crown ratio of a
    seen trunk (the same crown in the open), the foot goes on behind the crest, on
    the low ground's surface seen above the crest extended by its own step, to
    where the open tree's foot is, not onto the crest line."""
    from sketch2scene.objects.footprint import estimate_tree

    cam, drop, depth, open_depth, ground, low, h, side = _crest_scene(elevation_deg)
    s, e = cam.pixel_size_m, cam.elevation_rad
    rng = np.random.default_rng(13)
    err = _base_error
    crest_errors = []
    for _ in range(6):
        u = drop / np.tan(e) - rng.uniform(0.6, 1.2) / np.tan(e)
        xz = u * h + (rng.integers(-8, 8) + 0.5) * s * side
        base = (xz[0], -drop, xz[1])
        cut = _render_tree_over(cam, depth, base, 0.35, 9.0, 2.5)
        widths = cut.sum(axis=1)  # the trunk dropped, as a segmentation loses a sub-pixel one
        mask = cut & (np.arange(cut.shape[0]) <= np.flatnonzero(widths >= 0.5 * widths.max()).max())[:, None]
        seen = estimate_tree(_render_tree_over(cam, open_depth, base, 0.35, 9.0, 2.5), open_depth, cam, low)
        assert seen.trunk_gap_rows is not None and err(seen, base) <= s / np.sin(e) + 0.35 + 0.5 * s
        helped = estimate_tree(mask, depth, cam, ground, foot_ratio=seen.foot_below_top_rows / seen.crown_rows)
        assert helped.trunk_gap_rows is None  # the mask holds the crown only
        assert helped.base_m[1] == pytest.approx(-drop)
        assert np.hypot(helped.base_m[0] - seen.base_m[0], helped.base_m[2] - seen.base_m[2]) < 0.05
        # The crest line, where the foot was put before it went on behind the crest.
        bottom = np.flatnonzero(mask.any(axis=1))[-1]
        col = int(np.median(np.nonzero(mask[bottom])[0]))
        edge = bottom + int(np.flatnonzero(depth[bottom:-1, col] - depth[bottom + 1:, col] > drop)[0])
        crest = cam.unproject(np.array([col]), np.array([edge + 0.5]), np.array([depth[edge, col]]))[0]
        crest_errors.append(float(np.hypot(crest[0] - base[0], crest[2] - base[2])))
    assert min(crest_errors) > 0.5, crest_errors


@pytest.mark.parametrize("elevation_deg", [25.0, 35.0])
def test_tree_whose_trunk_is_seen_down_to_continuous_ground_keeps_its_foot(elevation_deg):
    """A tree on low ground a row or so above a cliff's crest line: its trunk is seen
    down to the low ground, which runs on below the mask before the crest breaks it
    off. Only an edge right below the trunk's last row could hide the rest of it, so
    a foot-to-crown ratio that reaches further (another tree's longer trunk) does not
    move this foot behind the crest."""
    from sketch2scene.objects.footprint import estimate_tree

    cam, drop, depth, open_depth, ground, low, h, side = _crest_scene(elevation_deg)
    s, e = cam.pixel_size_m, cam.elevation_rad
    rng = np.random.default_rng(14)
    checked = 0
    for _ in range(30):  # draws until 6 fit the scene this checks (nearly all do)
        if checked == 6:
            break
        # The trunk's front a row to a row and a half of low ground above the crest line.
        u = drop / np.tan(e) + 0.35 + rng.uniform(1.0, 1.5) * s / np.sin(e)
        xz = u * h + (rng.integers(-8, 8) + 0.5) * s * side
        base = (xz[0], -drop, xz[1])
        mask = _render_tree_over(cam, depth, base, 0.35, 9.0, 2.5)
        bottom = np.flatnonzero(mask.any(axis=1))[-1]
        col = int(np.median(np.nonzero(mask[bottom])[0]))
        steps = depth[bottom : bottom + 3, col] - depth[bottom + 1 : bottom + 4, col]
        if not (steps[0] < 2.0 * s / np.tan(e) and steps[1] > drop):
            continue  # the crest line is not the row after next
        checked += 1
        alone = estimate_tree(mask, depth, cam, ground)
        assert alone.trunk_gap_rows is not None
        longer = 1.3 * alone.foot_below_top_rows / alone.crown_rows
        assert estimate_tree(mask, depth, cam, ground, foot_ratio=longer).base_m == alone.base_m
        assert alone.base_m[1] == pytest.approx(-drop)
        assert _base_error(alone, base) <= s / np.sin(e) + 0.35 + 0.5 * s
    assert checked == 6


@pytest.mark.parametrize("elevation_deg", [25.0, 45.0])
def test_tree_foot_lies_on_the_masks_axis_between_pixel_columns(elevation_deg):
    """Across the view, the foot is on the crown's axis, which a symmetric mask gives to
    a fraction of a column: a tree between two pixel columns is not moved onto one."""
    from sketch2scene.geometry.camera import OrthoCamera
    from sketch2scene.objects.footprint import estimate_tree
    from sketch2scene.terrain.compile import ground_sampler
    from sketch2scene.terrain.grid import TerrainGrid

    cam = OrthoCamera(np.radians(45.0), np.radians(elevation_deg), 1.0, (0.0, 0.0, 0.0), 64, 64)
    grid = TerrainGrid(x0_m=-60.0, z0_m=-60.0, size_x_m=120.0, size_z_m=120.0, resolution=33)
    ground = ground_sampler(grid, np.zeros((33, 33)))
    side = cam.right[[0, 2]]
    across = []
    for k in range(8):
        offset = (k + 0.5) / 8 - 0.5  # of a column, about the image's central column boundary
        base = (offset * side[0], 0.0, offset * side[1])
        mask, depth = _render_tree_mask(cam, base, 0.35, 9.0, 2.6)
        est = estimate_tree(mask, depth, cam, ground)
        across.append(float((np.array(est.base_m) - np.array(base)) @ cam.right))
    # A pixel column's center would leave up to half a column (0.5 m) across.
    assert max(np.abs(across)) < 0.25 * cam.pixel_size_m, across


def _render_box_over(cam, depth, center_xz, base_y: float, yaw_rad: float, width_m: float, depth_m: float, height_m: float):
    """Mask (H, W) of a box building where its nearest hit along each pixel's ray
    (trimesh) is nearer than the ground's depth: ground in front hides its lower part."""
    import trimesh

    box = trimesh.creation.box(extents=(width_m, height_m, depth_m))
    box.apply_transform(trimesh.transformations.rotation_matrix(yaw_rad, [0, 1, 0]))
    box.apply_translation((center_xz[0], base_y + height_m / 2, center_xz[1]))
    return _seen_over(cam, depth, box)


@pytest.mark.parametrize("elevation_deg", [25.0, 35.0])
@pytest.mark.parametrize("inside_m", [0.5, 2.0])
def test_building_whose_lower_part_a_crest_hides_keeps_its_place_and_height(elevation_deg, inside_m):
    """A building on low ground behind a cliff's crest, its near corner in the strip
    the crest hides: the basemap right below part of the mask is the plateau in
    front, meters nearer, so neither the near boundary there nor the pixels below
    the mask say where the walls end. The fit keeps the building on the low ground
    at its place and height, rather than shrinking it onto the crest."""
    from sketch2scene.objects.footprint import box_corners, fit_box, ground_in_front

    cam, drop, depth, _, ground, _, h, side = _crest_scene(elevation_deg)
    w, d, tall, yaw = 8.0, 6.0, 7.0, 0.3
    # The near corner inside the hidden strip (drop / tan e beyond the cliff), while
    # some of the near walls' foot is seen: with the whole foot hidden, a taller box
    # further into the strip looks the same (docs/objects.md).
    corners = np.array(box_corners(0.0, 0.0, yaw, w, d))
    reach = -float((corners @ h).min())
    center = (drop / np.tan(cam.elevation_rad) - inside_m + reach) * h + 1.5 * side
    mask = _render_box_over(cam, depth, center, -drop, yaw, w, d, tall)
    hidden = ground_in_front(mask, depth, cam)
    assert mask.sum() > 200 and hidden.any()
    # Pixels of the plateau right below the mask: the crest hides the lower walls there.
    assert (hidden & np.roll(mask, 1, axis=0)).sum() >= 3
    est = fit_box(mask, np.zeros_like(mask), depth, cam, ground)
    assert float(np.hypot(*(np.asarray(est.center_m) - center))) < 1.0, (est, center)
    assert est.base_y_m == pytest.approx(-drop, abs=0.01)
    assert est.height_m == pytest.approx(tall, rel=0.1)


def _slope_scene(elevation_deg: float, slope_deg: float):
    """Ground sloping down away from the camera at slope_deg (a backslope; negative:
    rising away, facing the camera): camera, depth (H, W) of each pixel's ray by its
    own intersection with the plane, ground sampler, unit horizontal view direction."""
    from sketch2scene.geometry.camera import OrthoCamera
    from sketch2scene.terrain.compile import ground_sampler
    from sketch2scene.terrain.grid import TerrainGrid

    cam = OrthoCamera(np.radians(45.0), np.radians(elevation_deg), 0.5, (0.0, 0.0, 0.0), 96, 96)
    h = cam.horizontal[[0, 2]] / np.linalg.norm(cam.horizontal[[0, 2]])
    k = -np.tan(np.radians(slope_deg))  # y = k u, u along the view
    rows, cols = np.mgrid[0:cam.height_px, 0:cam.width_px]
    o = cam.unproject(cols.ravel(), rows.ravel(), np.zeros(rows.size))
    f = cam.forward
    depth = ((k * (o[:, [0, 2]] @ h) - o[:, 1]) / (f[1] - k * (f[[0, 2]] @ h))).reshape(rows.shape)
    xs, zs = np.meshgrid(np.linspace(-60, 60, 241), np.linspace(-60, 60, 241))
    grid = TerrainGrid(x0_m=-60.0, z0_m=-60.0, size_x_m=120.0, size_z_m=120.0, resolution=241)
    return cam, depth, ground_sampler(grid, k * (np.stack([xs, zs], -1) @ h)), h


@pytest.mark.parametrize("elevation_deg, slope_deg, noise_m", [(35.0, 28.0, 0.0), (25.0, 20.0, 0.0), (35.0, 0.0, 0.4)])
def test_steep_or_noisy_ground_below_a_building_hides_none_of_it(elevation_deg, slope_deg, noise_m):
    """Ground that only changes steeply below a building (a backslope a few degrees
    shallower than the view, whose depth steps are many level-ground steps) or
    carries noise is no crest in front: nothing below the mask counts as unknown,
    and the fit stays where it is."""
    from sketch2scene.objects.footprint import box_corners, fit_box, ground_in_front

    cam, depth, ground, h = _slope_scene(elevation_deg, slope_deg)
    w, d, tall, yaw = 8.0, 6.0, 7.0, 0.3
    center = np.zeros(2)
    corners = np.array(box_corners(0.0, 0.0, yaw, w, d))
    base = float(np.min(ground(corners[:, 0], corners[:, 1])))
    mask = _render_box_over(cam, depth, center, base, yaw, w, d, tall)
    seen = depth + np.random.default_rng(3).normal(0.0, noise_m, depth.shape) if noise_m else depth
    assert not ground_in_front(mask, seen, cam).any()
    est = fit_box(mask, np.zeros_like(mask), seen, cam, ground)
    assert float(np.hypot(*est.center_m)) < 0.7, est


def test_cliff_facing_the_camera_below_a_building_hides_none_of_it():
    """A building just behind the top of a vertical cliff that faces the camera: the
    cliff's depth grows down the image, no crest in front of the building."""
    from sketch2scene.objects.footprint import box_corners, fit_box, ground_in_front
    from sketch2scene.terrain.compile import ground_sampler
    from sketch2scene.terrain.grid import TerrainGrid

    cam, drop, _, _, _, _, h, side = _crest_scene(35.0)
    rows, cols = np.mgrid[0:cam.height_px, 0:cam.width_px]
    o = cam.unproject(cols.ravel(), rows.ravel(), np.zeros(rows.size))
    f = cam.forward
    u0, fu = o[:, [0, 2]] @ h, f[[0, 2]] @ h
    t_low, t_cliff, t_top = (-drop - o[:, 1]) / f[1], -u0 / fu, -o[:, 1] / f[1]
    y_cliff = o[:, 1] + t_cliff * f[1]
    # Low ground in front (u < 0), the cliff's face at u = 0, the plateau beyond.
    depth = np.where(u0 + t_low * fu < 0, t_low, np.where((y_cliff >= -drop) & (y_cliff <= 0), t_cliff, t_top)).reshape(rows.shape)
    xs, zs = np.meshgrid(np.linspace(-60, 60, 241), np.linspace(-60, 60, 241))
    grid = TerrainGrid(x0_m=-60.0, z0_m=-60.0, size_x_m=120.0, size_z_m=120.0, resolution=241)
    ground = ground_sampler(grid, np.where(np.stack([xs, zs], -1) @ h < 0, -drop, 0.0))
    w, d, tall, yaw = 8.0, 6.0, 7.0, 0.3
    reach = -float((np.array(box_corners(0.0, 0.0, yaw, w, d)) @ h).min())
    center = (1.0 + reach) * h + 1.5 * side
    mask = _render_box_over(cam, depth, center, 0.0, yaw, w, d, tall)
    assert not ground_in_front(mask, depth, cam).any()
    est = fit_box(mask, np.zeros_like(mask), depth, cam, ground)
    assert float(np.hypot(*(np.asarray(est.center_m) - center))) < 0.5, est
