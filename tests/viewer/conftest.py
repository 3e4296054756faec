import pytest


@pytest.fixture(scope="session")
def small_bundle(tmp_path_factory):
    """A compiled bundle (previews included) of a small synthetic scene: water,
    buildings and trees."""
    from sketch2scene.bundle.writer import write_bundle
    from sketch2scene.pipeline import compile_folder
    from sketch2scene.synth.render import synthesize
    from sketch2scene.synth.world import SynthOptions

    root = tmp_path_factory.mktemp("viewer")
    synthesize(root / "scene", SynthOptions(size_px=256, seed=3))
    write_bundle(compile_folder(root / "scene").bundle, root / "bundle")
    return root / "bundle"
