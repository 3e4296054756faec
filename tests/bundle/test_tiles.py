import json

import numpy as np
import pytest

from sketch2scene.bundle import tiles as T
from sketch2scene.errors import S2SError
from sketch2scene.examples import example_bundle


@pytest.fixture(scope="module")
def source():
    return example_bundle(seed=3, n_trees=30, n_prefabs=3)


def _world(tmp_path, bundle, count=(2, 2), name="world"):
    spec, tiles = T.split_bundle(bundle, count)
    target = tmp_path / name
    build = T.open_build(target)
    records = [T.write_tile(build, spec, t) for t in tiles]
    T.write_world(build, spec, records, target=target)
    return spec, tiles, target


def test_split_write_read_round_trip(tmp_path, source):
    spec, _, target = _world(tmp_path, source)
    world = T.read_world(target)
    assert world.tile_count == (2, 2) and world.spec.heightmap_resolution == 33
    h, s = source.terrain.heights, source.terrain.splat
    dens = source.details[0].density
    for i, j in [(0, 0), (1, 0), (0, 1), (1, 1)]:
        # The tile is the source slice, located by the grid arithmetic of the format.
        assert np.array_equal(world.heights(i, j), h[32 * j: 32 * j + 33, 32 * i: 32 * i + 33])
        assert np.array_equal(world.splat(i, j), s[32 * j: 32 * j + 32, 32 * i: 32 * i + 32])
        assert np.array_equal(world.details(i, j)["grass"], dens[32 * j: 32 * j + 32, 32 * i: 32 * i + 32])
        entry = world.tile_entry(i, j)
        x0, _, z0 = source.terrain.position_m
        assert entry["position"] == pytest.approx([x0 + 64 * i, 0.0, z0 + 48 * j])
    # Seams bit-equal, east and north.
    assert np.array_equal(world.heights(0, 0)[:, -1], world.heights(1, 0)[:, 0])
    assert np.array_equal(world.heights(0, 1)[:, -1], world.heights(1, 1)[:, 0])
    assert np.array_equal(world.heights(0, 0)[-1, :], world.heights(0, 1)[0, :])
    assert np.array_equal(world.heights(1, 0)[-1, :], world.heights(1, 1)[0, :])
    # Trees and prefabs go to the tile holding them (computed here from the geometry).
    x0, _, z0 = source.terrain.position_m
    for src, back in zip(source.trees, world.spec.trees):
        want = (min(int((src.position_m[0] - x0) // 64), 1), min(int((src.position_m[2] - z0) // 48), 1))
        assert back.tile == want and back.position_m == pytest.approx(src.position_m)
    assert sum(len(world.trees_of(i, j)) for i, j in world.indices()) == len(source.trees)
    assert {p.tile for p in world.spec.prefabs} <= set(world.indices())
    manifest = json.loads((target / "manifest.json").read_text())
    assert manifest["format"] == "sketch2scene.bundle/1.1"
    assert [t["index"] for t in manifest["terrain"]["tiles"]] == [[0, 0], [1, 0], [0, 1], [1, 1]]
    on_disk = {p.relative_to(target).as_posix() for p in target.rglob("*") if p.is_file()}
    assert set(manifest["files"]) == on_disk - {"manifest.json"}
    assert world.spec.blobs.keys() == source.blobs.keys()
    # A split of one smooth terrain: no seam, no splat jump.
    assert world.spec.report["world"]["seams"]["max_height_code_difference"] == 0
    assert world.spec.report["world"]["seam_warnings"] == []
    # Nothing else was left beside the world.
    assert sorted(p.name for p in tmp_path.iterdir()) == ["world"]


def test_two_builds_are_byte_identical(tmp_path, source):
    _world(tmp_path, source, name="a")
    _world(tmp_path, source, name="b")
    listing = lambda root: {p.relative_to(root).as_posix(): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}
    assert listing(tmp_path / "a") == listing(tmp_path / "b")


def test_tile_of_edges_and_outside():
    spec, _ = T.split_bundle(example_bundle(seed=0, n_trees=0, n_prefabs=0), (2, 2))
    x0, _, z0 = spec.position_m
    assert T.tile_of(spec, x0 + 63.9, z0 + 1) == (0, 0)
    assert T.tile_of(spec, x0 + 64.0, z0 + 48.0) == (1, 1)  # shared edge: east/north tile
    assert T.tile_of(spec, x0 - 0.3, z0 + 200) == (0, 1)  # past the border: the border tile


def test_killed_world_write_leaves_no_manifest_and_keeps_the_old_world(tmp_path, source):
    _, _, target = _world(tmp_path, source)
    before = (target / "manifest.json").read_bytes()
    spec, tiles = T.split_bundle(example_bundle(seed=4), (2, 2))
    build = T.open_build(target)
    records = [T.write_tile(build, spec, t) for t in tiles]
    with pytest.raises(RuntimeError):
        T.write_world(build, spec, records, target=target, _fail_after=2)
    assert not (build / "manifest.json").exists()  # the build folder is no world
    assert (target / "manifest.json").read_bytes() == before
    T.read_world(target)
    # --resume: the tiles survive and the world publishes without recomputing them.
    build = T.open_build(target, resume=True)
    done = T.completed_tiles(build, spec)
    assert sorted(done) == sorted(spec.indices())
    T.write_world(build, spec, done, target=target)
    assert (target / "manifest.json").read_bytes() != before
    assert np.array_equal(T.read_world(target).heights(1, 1), tiles[3].heights)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["world"]


def test_killed_tile_write_leaves_no_tile(tmp_path, source):
    spec, tiles = T.split_bundle(source, (2, 2))
    build = T.open_build(tmp_path / "w")
    T.write_tile(build, spec, tiles[0])
    with pytest.raises(RuntimeError):
        T.write_tile(build, spec, tiles[1], _fail_after=1)
    assert not (build / "tiles" / "1_0").exists()
    assert list(T.completed_tiles(build, spec)) == [(0, 0)]


def test_completed_tiles_ignores_a_tile_with_a_bad_hash(tmp_path, source):
    spec, tiles = T.split_bundle(source, (2, 2))
    build = T.open_build(tmp_path / "w")
    for t in tiles:
        T.write_tile(build, spec, t)
    path = build / "tiles" / "1_0" / "heightmap.r16"
    data = bytearray(path.read_bytes())
    data[100] ^= 0x01
    path.write_bytes(bytes(data))
    (build / "tiles" / "0_1" / "tile.json").unlink()
    assert sorted(T.completed_tiles(build, spec)) == [(0, 0), (1, 1)]
    # A spec of another resolution reuses nothing.
    other, _ = T.split_bundle(example_bundle(seed=3, resolution=129), (2, 2))
    assert T.completed_tiles(build, other) == {}


def test_write_world_refuses_a_missing_tile(tmp_path, source):
    spec, tiles = T.split_bundle(source, (2, 2))
    build = T.open_build(tmp_path / "w")
    records = [T.write_tile(build, spec, t) for t in tiles[:3]]
    with pytest.raises(S2SError) as err:
        T.write_world(build, spec, records, target=tmp_path / "w")
    codes = [p.code for p in err.value.problems]
    assert "S2S-E071" in codes and "[1, 1]" in str(err.value)
    assert not (tmp_path / "w").exists() and not (build / "manifest.json").exists()


def test_write_world_refuses_a_seam_that_differs(tmp_path, source):
    spec, tiles = T.split_bundle(source, (2, 2))
    tiles[1].heights = tiles[1].heights.copy()
    tiles[1].heights[7, 0] ^= 0x0100  # west edge of (1, 0): its vertex 7 now differs from (0, 0)'s east edge
    build = T.open_build(tmp_path / "w")
    records = [T.write_tile(build, spec, t) for t in tiles]
    with pytest.raises(S2SError) as err:
        T.write_world(build, spec, records, target=tmp_path / "w")
    seams = [p for p in err.value.problems if p.code == "S2S-E070"]
    assert len(seams) == 1 and "[0, 0] and [1, 0]" in seams[0].message and seams[0].actual == 256
    assert not (tmp_path / "w").exists()


def test_splat_jump_across_an_edge_is_a_warning(tmp_path, source):
    spec, tiles = T.split_bundle(source, (2, 2))
    s = np.zeros_like(tiles[3].splat)
    s[:, :, 3] = 255  # tile (1, 1) all the last layer: a hard edge towards (0, 1) and (1, 0)
    tiles[3].splat = s
    build = T.open_build(tmp_path / "w")
    records = [T.write_tile(build, spec, t) for t in tiles]
    problems, stats = T.check_tiles(build, spec, records)
    warned = {(p.file, p.pointer) for p in problems if p.code == "S2S-W070"}
    assert warned == {("tiles/0_1/splat_0.png", "east edge"), ("tiles/1_0/splat_0.png", "north edge")}
    assert stats["max_splat_jump"] > 100


def test_split_refuses_grids_that_do_not_divide():
    b = example_bundle(seed=0)
    with pytest.raises(ValueError):
        T.split_bundle(b, (2, 1))
    with pytest.raises(ValueError):
        T.split_bundle(b, (3, 3))
    with pytest.raises(ValueError):
        T.split_bundle(b, (4, 4))  # tiles of 17 heights: below Unity's 33


def test_publish_reads_no_tile_file_of_a_tile_just_written(tmp_path, source, monkeypatch):
    from sketch2scene.bundle import codecs
    from sketch2scene.bundle.validate import rules

    spec, tiles = T.split_bundle(source, (2, 2))
    target = tmp_path / "w"
    build = T.open_build(target)
    records = [T.write_tile(build, spec, t) for t in tiles]

    def refuse(*args, **kwargs):
        raise AssertionError("publish decoded a tile file")

    with monkeypatch.context() as m:
        for name in ("decode_r16", "decode_splatmap", "open_png"):
            m.setattr(codecs, name, refuse)
        m.setattr(rules, "check_splatmaps", refuse)
        m.setattr(rules, "check_density", refuse)
        T.write_world(build, spec, records, target=target)
    # Read by the ordinary validator (every file hashed, every tile decoded): valid.
    from sketch2scene.bundle.validate import validate_bundle

    assert [p for p in validate_bundle(target) if p.is_error] == []


def _replace_file(path, data):
    # As an editor saves: a new file renamed over the old one (a new inode, the same size).
    tmp = path.with_name(path.name + ".new")
    tmp.write_bytes(data)
    tmp.replace(path)


@pytest.mark.parametrize("fingerprint", [True, False])
def test_publish_refuses_a_tile_file_changed_after_its_task(tmp_path, source, fingerprint):
    spec, tiles = T.split_bundle(source, (2, 2))
    target = tmp_path / "w"
    build = T.open_build(target)
    records = [T.write_tile(build, spec, t) for t in tiles]
    if not fingerprint:  # records read back without the in-memory fingerprint: every tile is hashed
        records = [T.public_record(r) for r in records]
    path = build / "tiles" / "1_1" / "heightmap.r16"
    data = bytearray(path.read_bytes())
    data[10] ^= 0x01
    _replace_file(path, bytes(data))
    with pytest.raises(S2SError) as err:
        T.write_world(build, spec, records, target=target)
    bad = [p for p in err.value.problems if p.code == "S2S-E074"]
    assert [p.file for p in bad] == ["tiles/1_1/heightmap.r16"] and "sha256" in bad[0].message
    assert not target.exists() and not (build / "manifest.json").exists()


def test_record_edges_are_the_tile_files_edges(tmp_path, source):
    # The edges publish checks (from tile.json) are those the files hold.
    spec, tiles = T.split_bundle(source, (2, 2))
    build = T.open_build(tmp_path / "w")
    for t in tiles:
        record = T.write_tile(build, spec, t)
        on_disk = json.loads((build / T.tile_record_path(t.index)).read_bytes())
        assert on_disk == T.public_record(record) and T.STAT_KEY not in on_disk
        h, s, maxima = T.summary_edges(on_disk["edges"], spec.heightmap_resolution, spec.alphamap_resolution, len(spec.layers))
        from sketch2scene.bundle import codecs

        heights = codecs.decode_r16((build / T.tile_heightmap_path(t.index)).read_bytes(), spec.heightmap_resolution)
        for side, edge in T.tile_edges(heights).items():
            assert np.array_equal(h[side], edge)
        for side in ("west", "east", "south", "north"):
            assert np.array_equal(s[side], T.splat_edges(t.splat)[side])
        assert maxima == {name: int(d.max()) for name, d in t.details.items()}
