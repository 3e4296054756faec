"""Sketch colors -> categories: the paper's colors, drift, anti-aliasing, outlines,
transparency, custom legends and their errors."""
import json

import numpy as np
import pytest
from PIL import Image, ImageDraw, ImageFilter

from sketch2scene.defaults import SKETCH_DEFAULT_LEGEND, SketchOptions
from sketch2scene.errors import S2SError
from sketch2scene.sketch.files import load_sketch


def _png(tmp_path, img, name="s.png"):
    path = tmp_path / name
    Image.fromarray(img).save(path)
    return path


def test_default_colors_and_drifted_shades_map_to_their_category(tmp_path):
    img = np.full((64, 64 * 6, 3), 255, np.uint8)
    rng = np.random.default_rng(0)
    for k, color in enumerate(SKETCH_DEFAULT_LEGEND.values()):
        shade = np.clip(np.array(color) + rng.integers(-25, 26) + rng.integers(-10, 11, 3), 0, 255)
        img[8:56, 64 * k + 8: 64 * k + 56] = shade
    sketch = load_sketch(_png(tmp_path, img))
    assert sketch.categories == list(SKETCH_DEFAULT_LEGEND)
    for k in range(len(SKETCH_DEFAULT_LEGEND)):
        block = sketch.masks[:, 8:56, 64 * k + 8: 64 * k + 56]
        assert block[k].mean() > 0.97, (sketch.categories[k], block.mean(axis=(1, 2)))
        assert block.sum(axis=0).max() <= 1
    assert not sketch.masks[:, :, 64 * 5:].any(), "white is blank"


def test_antialiased_edges_and_blurred_pencil_outlines_are_not_strokes(tmp_path):
    im = Image.new("RGB", (200, 200), "white")
    d = ImageDraw.Draw(im)
    d.ellipse([40, 40, 160, 160], fill=SKETCH_DEFAULT_LEGEND["water"], outline=(20, 20, 20), width=2)
    im = im.filter(ImageFilter.GaussianBlur(1.0))
    sketch = load_sketch(_png(tmp_path, np.asarray(im)))
    road = sketch.mask("road")
    water = sketch.mask("water")
    assert road.sum() == 0, "the gray halo of an outline must not become a road"
    yy, xx = np.mgrid[0:200, 0:200]
    inside = (xx - 100) ** 2 + (yy - 100) ** 2 < 55 ** 2
    assert water[inside].mean() > 0.99 and water[~inside & ((xx - 100) ** 2 + (yy - 100) ** 2 > 64 ** 2)].sum() == 0


def test_transparent_pixels_are_blank(tmp_path):
    rgba = np.zeros((32, 32, 4), np.uint8)
    rgba[..., :3] = SKETCH_DEFAULT_LEGEND["tree"]
    rgba[:, 16:, 3] = 255
    path = tmp_path / "a.png"
    Image.fromarray(rgba, "RGBA").save(path)
    tree = load_sketch(path).mask("tree")
    assert tree[:, 18:].all() and not tree[:, :14].any()


def test_unmatched_ink_is_counted(tmp_path):
    img = np.full((40, 40, 3), 255, np.uint8)
    img[10:30, 10:30] = (255, 0, 255)  # magenta: no legend color
    sketch = load_sketch(_png(tmp_path, img))
    assert sketch.unmatched_px == 400 and not sketch.masks.any()


def test_custom_legend(tmp_path):
    legend = {"format": "sketch2scene.legend/1",
              "categories": [{"name": "water", "colors": ["#ff00ff"]}, {"name": "pine", "colors": ["#000080"]},
                             {"name": "sand", "colors": ["#ffff00"]}], "blank": ["#ffffff"]}
    (tmp_path / "legend.json").write_text(json.dumps(legend))
    img = np.full((40, 120, 3), 255, np.uint8)
    img[:, :40] = (250, 5, 250)
    img[:, 40:80] = (0, 0, 128)
    img[:, 80:] = (255, 255, 0)
    sketch = load_sketch(_png(tmp_path, img), SketchOptions(), tmp_path / "legend.json")
    assert sketch.categories == ["water", "pine", "sand"]
    assert sketch.mask("water")[:, 2:38].all() and sketch.mask("pine")[:, 42:78].all() and sketch.mask("sand")[:, 82:].all()


@pytest.mark.parametrize("doc, pointer", [
    ({"format": "sketch2scene.legend/1", "categories": [{"name": "volcano", "colors": ["#ff0000"]}]}, "/categories/0/name"),
    ({"format": "sketch2scene.legend/1", "categories": [{"name": "water", "colors": ["red"]}]}, "/categories/0/colors/0"),
    ({"format": "sketch2scene.legend/1", "categories": [{"name": "water", "colors": ["#0000ff"]},
                                                        {"name": "water", "colors": ["#0000fe"]}]}, "/categories/1/name"),
    ({"format": "other/1", "categories": []}, "/categories"),
])
def test_bad_legend_names_the_field(tmp_path, doc, pointer):
    (tmp_path / "legend.json").write_text(json.dumps(doc))
    img = np.full((32, 32, 3), 255, np.uint8)
    with pytest.raises(S2SError) as exc:
        load_sketch(_png(tmp_path, img), SketchOptions(), tmp_path / "legend.json")
    problems = exc.value.problems
    assert all(p.code == "S2S-E121" for p in problems)
    assert any(p.pointer == pointer or (p.pointer or "").startswith(pointer) for p in problems), [p.format() for p in problems]
    assert all(p.file.endswith("legend.json") for p in problems)


def test_a_thin_stroke_drawn_alone_is_kept(tmp_path):
    img = np.full((120, 120, 3), 255, np.uint8)
    img[59:61, 10:110] = SKETCH_DEFAULT_LEGEND["road"]  # a 2 px road, no outline
    road = load_sketch(_png(tmp_path, img)).mask("road")
    assert road[59:61, 12:108].mean() > 0.9


def test_faint_outline_rims_of_a_fill_are_not_road(tmp_path):
    """A thin blurred outline too light to count as ink mixes with the fill into an
    olive gray nearer the road's color than the fill's: the rim is blanked, and a
    road drawn against the same house is kept whole."""
    im = Image.new("RGB", (200, 200), "white")
    d = ImageDraw.Draw(im)
    d.polygon([(40, 40), (120, 52), (112, 130), (36, 118)], fill=SKETCH_DEFAULT_LEGEND["building"], outline=(30, 30, 30))
    d.rectangle([124, 20, 140, 190], fill=SKETCH_DEFAULT_LEGEND["road"])  # touches nothing but white
    d.rectangle([60, 131, 70, 190], fill=SKETCH_DEFAULT_LEGEND["road"])  # drawn up against the house
    im = im.filter(ImageFilter.GaussianBlur(0.8))
    from scipy import ndimage

    road = load_sketch(_png(tmp_path, np.asarray(im))).mask("road")
    _, n = ndimage.label(road, structure=np.ones((3, 3)))
    assert n == 2, "only the two drawn roads"
    assert road[30:185, 126:139].all() and road[140:185, 62:69].all()


def test_the_example_sketch_has_one_road():
    from pathlib import Path

    from scipy import ndimage

    path = Path(__file__).resolve().parents[2] / "examples" / "sketches" / "river-village.png"
    _, n = ndimage.label(load_sketch(path).mask("road"), structure=np.ones((3, 3)))
    assert n == 1
