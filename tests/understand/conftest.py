"""Tiny models and a synthetic scene with ground truth, built once per session."""
from pathlib import Path

import numpy as np
import pytest


@pytest.fixture(scope="session")
def synth_scene(tmp_path_factory) -> Path:
    from sketch2scene.synth.render import synthesize
    from sketch2scene.synth.world import SynthOptions

    root = tmp_path_factory.mktemp("understand") / "synth"
    synthesize(root, SynthOptions(size_px=384, seed=2, n_buildings=6, n_trees=20))
    return root


def read_exr_depth(path: Path) -> np.ndarray:
    import OpenEXR

    with OpenEXR.File(str(path), separate_channels=True) as f:
        return np.asarray(f.channels()["Z"].pixels, dtype=np.float64)


@pytest.fixture(scope="session")
def tiny_models(tmp_path_factory, synth_scene) -> dict:
    """Random tiny detector and segmenter; the depth model fitted to the synthetic
    scene's disparity so its output can be calibrated."""
    from PIL import Image

    from .tiny_models import build_tiny_inpainter, build_tiny_models, fit_tiny_depth

    paths = build_tiny_models(tmp_path_factory.mktemp("models"))
    paths["inpainter"] = build_tiny_inpainter(tmp_path_factory.mktemp("inpainter"))
    rgb = np.asarray(Image.open(synth_scene / "basemap.png").convert("RGB"))
    fit_tiny_depth(paths["depth"], rgb, 1.0 / (1000.0 + read_exr_depth(synth_scene / "depth.exr")))
    return paths
