"""Layout fidelity, measured end to end (sketch -> world -> bundle, the direct route;
one case also by the image route: world -> concept image -> compile) on sketches
drawn by code, clean and rough: IoU between the sketch warped to the ground and the
bundle's water bodies, road texels, building footprints."""
import pytest

from sketch2scene.defaults import SketchOptions
from sketch2scene.sketch.build import compile_sketch
from sketch2scene.sketch.files import load_sketch
from sketch2scene.synth.sketches import KINDS, save_sketch

THRESHOLDS = {"water": 0.8, "road": 0.8, "building": 0.7}
CASES = ([(kind, rough, "iso", False) for kind in KINDS for rough in (False, True)]
         + [("lake_town", True, "top", False), ("crossroads", False, "top", False), ("river_village", True, "iso", True)])


@pytest.mark.parametrize("kind, rough, view, via_image", CASES,
                         ids=[f"{k}-{'rough' if r else 'clean'}-{v}{'-via-image' if i else ''}" for k, r, v, i in CASES])
def test_bundle_follows_the_sketch(tmp_path, kind, rough, view, via_image):
    path = tmp_path / "sketch.png"
    save_sketch(path, kind, 512, seed=7 if rough else 0, rough=rough)
    opts = SketchOptions(view=view, seed=3, via_image=via_image)
    result = compile_sketch(load_sketch(path, opts), opts)
    fidelity = result.fidelity
    assert "building" in fidelity
    for role, minimum in THRESHOLDS.items():
        if role in fidelity:
            assert fidelity[role]["iou"] >= minimum, (role, fidelity)
    # The report carries the same figures, and every drawn role was measured.
    assert result.compile.bundle.report["sketch"]["layout_fidelity_iou"] == fidelity
    drawn = {role for role, mask in result.world.intent.items() if mask.any()}
    assert drawn == set(fidelity)
