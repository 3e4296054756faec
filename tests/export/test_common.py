"""An export replaces only what an earlier export wrote: a file a user put into an
export folder or a USD stage's texture folder keeps the folder, and every output of a
command is checked before any is written."""
import pytest

from sketch2scene.bundle.writer import EXPORT_LISTING
from sketch2scene.cli import main
from sketch2scene.errors import S2SError
from sketch2scene.examples import example_bundle
from sketch2scene.export.godot import export_terrain3d
from sketch2scene.export.unreal import export_unreal
from sketch2scene.export.usd import export_usd


@pytest.fixture(scope="module")
def bundle():
    return example_bundle(resolution=33, seed=6)


@pytest.mark.parametrize("export", [export_unreal, export_terrain3d], ids=["unreal", "terrain3d"])
def test_a_file_added_to_an_earlier_export_keeps_it(bundle, tmp_path, export):
    out = tmp_path / "out"
    export(bundle, out)
    listed = (out / EXPORT_LISTING).read_text().splitlines()
    assert sorted(p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file() and p.name != EXPORT_LISTING) == listed
    export(bundle, out)  # an earlier export, exactly: replaced
    (out / "mynotes.txt").write_text("mine")
    with pytest.raises(S2SError) as exc:
        export(bundle, out)
    assert exc.value.problems[0].code == "S2S-E140" and "mynotes.txt" in exc.value.problems[0].message
    assert (out / "mynotes.txt").read_text() == "mine"
    (out / "mynotes.txt").unlink()
    export(bundle, out)


def test_a_folder_without_the_listing_is_not_an_earlier_export(bundle, tmp_path):
    out = tmp_path / "ue"
    (out / "sub").mkdir(parents=True)
    (out / "landscape.json").write_text("{}")  # looks like an export, lists nothing
    with pytest.raises(S2SError) as exc:
        export_unreal(bundle, out)
    assert exc.value.problems[0].code == "S2S-E140" and EXPORT_LISTING in exc.value.problems[0].message
    assert (out / "landscape.json").read_text() == "{}"


def test_usd_texture_folder_with_a_users_file_is_kept(bundle, tmp_path):
    stage = tmp_path / "foo.usdc"
    tex = tmp_path / "foo_textures"
    tex.mkdir()
    (tex / "mywork.txt").write_text("important")
    with pytest.raises(S2SError) as exc:
        export_usd(bundle, stage)
    assert "mywork.txt" in exc.value.problems[0].message
    assert (tex / "mywork.txt").read_text() == "important" and not stage.exists()
    (tex / "mywork.txt").unlink()
    export_usd(bundle, stage)
    export_usd(bundle, stage)  # the earlier export's folder, exactly: replaced
    assert (tex / EXPORT_LISTING).is_file() and stage.is_file()


def test_gltf_with_terrain3d_writes_nothing_when_the_terrain3d_folder_is_taken(tmp_path, capsys):
    assert main(["example", "-o", str(tmp_path / "b"), "--resolution", "33"]) == 0
    taken = tmp_path / "t3d"
    taken.mkdir()
    (taken / "keep.txt").write_text("keep")
    assert main(["export-gltf", str(tmp_path / "b"), "-o", str(tmp_path / "g.glb"), "--terrain3d", str(taken)]) == 1
    err = capsys.readouterr().err
    assert "S2S-E140" in err and "Terrain3D export" in err
    assert not (tmp_path / "g.glb").exists() and (taken / "keep.txt").read_text() == "keep"
