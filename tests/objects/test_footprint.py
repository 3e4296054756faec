"""The box fit's fused loss against the numpy coverage it replaces."""
import numpy as np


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
