"""`make demo` is the first thing a newcomer runs: it must keep working end to end."""
from sketch2scene.cli import main


def test_demo_builds_validates_and_exports(tmp_path, capsys):
    assert main(["demo", "-o", str(tmp_path / "demo"), "--size", "384"]) == 0
    out = capsys.readouterr().out
    assert out.count("pxr.UsdValidation: no errors") == 2 and out.count(" valid;") == 2
    for name in ("sketch", "synthetic"):
        assert (tmp_path / "demo" / f"{name}-bundle" / "previews" / "contact-sheet.png").is_file()
        assert (tmp_path / "demo" / f"{name}.usdc").is_file()
        assert (tmp_path / "demo" / f"{name}-unreal" / "heightmap.png").is_file()
        assert (tmp_path / "demo" / f"{name}.glb").is_file()
        assert (tmp_path / "demo" / f"{name}-terrain3d" / "height.exr").is_file()
