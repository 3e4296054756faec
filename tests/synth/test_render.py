"""Rendered rugged scenes: the depth a scene folder stores lies on the true ground
(the scene-format camera written out here), every depth kind maps back to it with
the truth parameters, and the same seed gives the same bytes."""
import ast
import hashlib
import json
import math
from pathlib import Path

import numpy as np
import pytest
import trimesh
from PIL import Image

from sketch2scene.world import raycast
from sketch2scene.synth.render import hidden_ground, synthesize
from sketch2scene.synth.rugged import RuggedOptions
from sketch2scene.synth.world import CLASSES

SCENE = dict(size_px=192, grid_resolution=257, seed=104, water="sea", relief_m=110.0, elevation_deg=30.0,
             n_buildings=4, n_trees=15)
KINDS = ["metric", "affine", "disparity", "noisy_affine", "noisy_disparity"]


@pytest.fixture(scope="module")
def scenes(tmp_path_factory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("rugged")
    out = {}
    for kind in KINDS:
        synthesize(root / kind, RuggedOptions(depth_kind=kind, **SCENE))
        out[kind] = root / kind
    return out


def read_depth(scene: Path) -> np.ndarray:
    import OpenEXR

    doc = json.loads((scene / "scene.json").read_text())
    with OpenEXR.File(str(scene / doc["depth"]["path"]), separate_channels=True) as exr:
        return np.asarray(exr.channels()["Z"].pixels, dtype=np.float64)


def unproject(doc: dict, depth: np.ndarray) -> np.ndarray:
    """World points (H, W, 3) of every pixel, by docs/scene-format.md:
    P = center + ((i + 0.5) - W/2) s r + (H/2 - (j + 0.5)) s u + d f."""
    cam = doc["camera"]
    a, e = math.radians(cam["azimuth_deg"]), math.radians(cam["elevation_deg"])
    f = np.array([math.sin(a) * math.cos(e), -math.sin(e), math.cos(a) * math.cos(e)])
    r = np.array([math.cos(a), 0.0, -math.sin(a)])
    u = np.array([math.sin(a) * math.sin(e), math.cos(e), math.cos(a) * math.sin(e)])
    h, w = depth.shape
    j, i = np.meshgrid(np.arange(h), np.arange(w), indexing="ij")
    s = cam["pixel_size_m"]
    return (np.asarray(cam["center_m"]) + (((i + 0.5) - w / 2) * s)[..., None] * r
            + ((h / 2 - (j + 0.5)) * s)[..., None] * u + depth[..., None] * f)


def mesh_height(heights: np.ndarray, x0: float, z0: float, size: float, x: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Height of the triangulated grid (each cell split along the diagonal from
    its (row, col + 1) corner to its (row + 1, col) corner) at world x, z."""
    g = heights.shape[0] - 1
    cx, cz = (x - x0) / size * g, (z - z0) / size * g
    col, row = np.clip(np.floor(cx).astype(int), 0, g - 1), np.clip(np.floor(cz).astype(int), 0, g - 1)
    fu, fv = cx - col, cz - row
    h00, h01 = heights[row, col], heights[row, col + 1]
    h10, h11 = heights[row + 1, col], heights[row + 1, col + 1]
    lower = fu + fv <= 1.0  # the triangle (00, 10, 01)
    return np.where(lower, h00 + fu * (h01 - h00) + fv * (h10 - h00),
                    h11 + (1 - fu) * (h10 - h11) + (1 - fv) * (h01 - h11))


def test_metric_depth_lies_on_the_true_ground(scenes):
    scene = scenes["metric"]
    doc = json.loads((scene / "scene.json").read_text())
    truth = json.loads((scene / "ground_truth" / "truth.json").read_text())
    heights = np.load(scene / "ground_truth" / "heightmap.npy")
    labels = np.asarray(Image.open(scene / "terrain_labels.png"))
    depth = read_depth(scene)
    p = unproject(doc, depth)
    x0, z0, size = truth["extent_m"]
    ground = np.isfinite(depth) & (labels != 255) & (labels != CLASSES.index("water"))
    assert ground.sum() > 5000
    inside = ground & (p[..., 0] > x0) & (p[..., 0] < x0 + size) & (p[..., 2] > z0) & (p[..., 2] < z0 + size)
    assert inside.sum() == ground.sum()
    err = p[..., 1][ground] - mesh_height(heights, x0, z0, size, p[..., 0][ground], p[..., 2][ground])
    assert np.abs(err).max() < 2e-3, np.abs(err).max()
    water = np.isfinite(depth) & (labels == CLASSES.index("water"))
    # A water pixel shows the water plane, or the bank where the nearest grid
    # vertex (the label's) is under water: either way it lies on a true surface.
    on_plane = np.abs(p[..., 1][water] - truth["water_level_m"]) < 2e-3
    on_bank = np.abs(p[..., 1][water] - mesh_height(heights, x0, z0, size, p[..., 0][water], p[..., 2][water])) < 2e-3
    assert (on_plane | on_bank).all() and on_plane.mean() > 0.9
    # The image centre's ray meets the ground at depth 0 (centre_m on the surface).
    h, w = depth.shape
    assert abs(depth[h // 2 - 1 : h // 2 + 1, w // 2 - 1 : w // 2 + 1]).min() < 3 * doc["camera"]["pixel_size_m"]
    # The truth's own copy of the metric depth is the stored one.
    assert np.array_equal(np.load(scene / "ground_truth" / "depth_m.npy"), depth.astype(np.float32), equal_nan=True)


def invert(stored: np.ndarray, p: dict) -> np.ndarray:
    if p["kind"] == "metric":
        return stored
    if p["kind"] in ("disparity", "noisy_disparity"):
        return p["A"] / (stored - p["t"]) + p["B"]
    return p["a"] * stored + p["b"]


@pytest.mark.parametrize("kind", KINDS)
def test_each_depth_kind_maps_back_to_the_metric_depth(scenes, kind):
    metric = read_depth(scenes["metric"])
    scene = scenes[kind]
    doc = json.loads((scene / "scene.json").read_text())
    truth = json.loads((scene / "ground_truth" / "truth.json").read_text())
    model = truth["depth_model"]
    assert model["kind"] == kind
    assert doc["format"] == "sketch2scene.scene/1"
    assert doc["depth"]["kind"] == {"noisy_affine": "affine", "noisy_disparity": "disparity"}.get(kind, kind)
    assert doc["camera"] == json.loads((scenes["metric"] / "scene.json").read_text())["camera"]
    stored = read_depth(scene)
    assert np.array_equal(np.isnan(stored), np.isnan(metric))
    ok = np.isfinite(metric)
    err = invert(stored, model)[ok] - metric[ok]
    span = np.ptp(metric[ok])
    if kind == "noisy_affine":
        bound = (model["warp_frac"] + model["warp_scale_frac"] + 6 * model["noise_frac"]) * span
        assert np.median(np.abs(err)) < bound
        assert np.sqrt(np.mean(err ** 2)) > 0.2 * model["warp_frac"] * span  # the errors are there
    elif kind == "noisy_disparity":
        # The errors are fractions of the disparity's range: in meters, its
        # sensitivity dd/dp = -A / (p - t)^2 over the scene.
        clean = model["A"] / (metric[ok] - model["B"]) + model["t"]
        assert model["disparity_range"] == pytest.approx(np.ptp(clean), rel=1e-5)
        frac = model["warp_frac"] + model["warp_scale_frac"] + 6 * model["noise_frac"]
        assert np.median(np.abs(err)) < frac * model["disparity_range"] * np.max(model["A"] / (clean - model["t"]) ** 2)
        assert np.sqrt(np.mean(err ** 2)) > 0.2 * model["warp_frac"] * model["disparity_range"] * np.min(
            model["A"] / (clean - model["t"]) ** 2)
    else:
        assert np.abs(err).max() < 2e-6 * (span + np.abs(metric[ok]).max()) * (10 if kind == "disparity" else 1)
    if kind in ("affine", "noisy_affine"):
        assert truth["depth_affine"] == {"a": model["a"], "b": model["b"]}
    else:
        assert truth["depth_affine"] is None
    assert "_truth" not in doc["depth"] and "_model" not in doc["depth"]


def test_truth_lists_the_faults_and_hidden_ground(scenes):
    scene = scenes["metric"]
    truth = json.loads((scene / "ground_truth" / "truth.json").read_text())
    assert truth["features"]["generator"] == "rugged" and len(truth["features"]["faults"]) == 2
    hidden = np.load(scene / "ground_truth" / "hidden.npy")
    assert hidden.shape == (257, 257) and hidden.dtype == bool and 0.1 < hidden.mean() < 0.6


def _digest(root: Path) -> dict:
    return {p.relative_to(root).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(root.rglob("*")) if p.is_file()}


def test_same_seed_same_bytes(scenes, tmp_path):
    synthesize(tmp_path / "again", RuggedOptions(depth_kind="noisy_affine", **SCENE))
    assert _digest(tmp_path / "again") == _digest(scenes["noisy_affine"])
    synthesize(tmp_path / "other", RuggedOptions(depth_kind="noisy_affine", **dict(SCENE, seed=105)))
    other = _digest(tmp_path / "other")
    assert other["depth.exr"] != _digest(scenes["noisy_affine"])["depth.exr"]


def test_ray_caster_on_an_analytic_scene():
    """A plane and a box: distances, kinds and normals of first hits (Embree;
    the numpy fallback needs rtree, which this environment lacks)."""
    ground = trimesh.Trimesh([[-10, 0, -10], [10, 0, -10], [10, 0, 10], [-10, 0, 10]], [[0, 2, 1], [0, 3, 2]], process=False)
    box = trimesh.creation.box((2.0, 2.0, 2.0))
    box.apply_translation((3.0, 1.0, 0.0))  # top at y = 2
    origins = np.array([[0.0, 10.0, 0.0], [3.0, 10.0, 0.0], [50.0, 10.0, 0.0], [-9.5, 10.0, 9.5]])
    down = np.array([0.0, -1.0, 0.0])
    assert trimesh.ray.has_embree
    t, kind, normal = raycast.cast([(ground, -1), (box, 7)], origins, down)
    assert t[0] == pytest.approx(10.0, abs=1e-12) and kind[0] == -1
    assert t[1] == pytest.approx(8.0, abs=1e-12) and kind[1] == 7 and np.allclose(normal[1], [0, 1, 0])
    assert np.isnan(t[2]) and kind[2] == 0
    assert t[3] == pytest.approx(10.0, abs=1e-12)
    assert abs(abs(normal[0] @ down) - 1.0) < 1e-12
    # Slanted rays: the exact plane distance, not Embree's float32 one.
    slant = np.array([0.3, -1.0, 0.2]) / np.linalg.norm([0.3, -1.0, 0.2])
    t, _, _ = raycast.cast([(ground, -1)], np.array([[0.1, 7.0, -0.2]]), slant)
    assert t[0] == pytest.approx(7.0 / -slant[1], abs=1e-12)


def test_hidden_ground_saved_is_what_the_ray_caster_finds(scenes):
    from sketch2scene.synth.rugged import make_rugged_world

    world = make_rugged_world(RuggedOptions(**SCENE))
    assert np.array_equal(hidden_ground(world, world.options.azimuth_deg, 30.0),
                          np.load(scenes["metric"] / "ground_truth" / "hidden.npy"))


# The oracle: the world package and synth's generators, renderer and evaluation.
ORACLE_MODULES = ["world/model.py", "world/raycast.py", "world/render.py", "synth/rugged.py", "synth/monocular.py",
                  "synth/render.py", "synth/world.py", "synth/evaluate.py", "synth/messy.py"]
# What the oracle may read of the rest of the package: the bundle model it scores.
READS = {"bundle.model"}
ALLOWED = {"numpy", "scipy", "trimesh", "embreex", "PIL", "OpenEXR", "skimage", "cv2", "pycocotools",
           "__future__", "dataclasses", "functools", "io", "math", "json", "pathlib", "sys", "typing"}


@pytest.mark.parametrize("name", ORACLE_MODULES)
def test_the_oracle_imports_nothing_of_the_compiler(name):
    """The generator is a test oracle: it may use numerical libraries, the world
    package and its own modules, never the compiler's geometry, terrain, objects or
    scene code."""
    src = Path(__file__).parents[2] / "compiler" / "sketch2scene" / name
    package = name.split("/")[0]
    tree = ast.parse(src.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            roots = [a.name.split(".")[0] for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:  # relative: an oracle module, or the bundle model it scores
                target = f"{package}/{node.module}" if node.level == 1 else (node.module or "").replace(".", "/")
                assert node.level <= 2 and (target + ".py" in ORACLE_MODULES or (node.level == 2 and node.module in READS)), \
                    (name, node.level, node.module)
                continue
            roots = [node.module.split(".")[0]]
        else:
            continue
        assert set(roots) <= ALLOWED, (name, roots)


def test_cli_writes_a_rugged_scene(tmp_path):
    from sketch2scene.cli import main

    out = tmp_path / "cli"
    assert main(["synth", "-o", str(out), "--rugged", "--water", "lake", "--depth-kind", "disparity",
                 "--size", "128", "--buildings", "2", "--trees", "5", "--seed", "9", "--elevation", "35"]) == 0
    doc = json.loads((out / "scene.json").read_text())
    truth = json.loads((out / "ground_truth" / "truth.json").read_text())
    assert doc["depth"]["kind"] == "disparity" and truth["depth_model"]["kind"] == "disparity"
    assert doc["camera"]["elevation_deg"] == 35.0 and truth["features"]["water"] == "lake"
    assert truth["extent_m"][2] == 400.0
