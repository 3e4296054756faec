"""Reading messy sketches (synth/messy.py: truth drawn before any style) against the
issue's targets, and the reader's single rules: paper and light, hue matching,
unmatched colors, outlines, thin lines, rulings, legend boxes, drawing fidelity."""
import json
from pathlib import Path

import numpy as np
import pytest
from PIL import Image, ImageDraw

from sketch2scene.defaults import SKETCH_DEFAULT_LEGEND, SketchOptions
from sketch2scene.sketch.build import sketch_world
from sketch2scene.sketch.fidelity import drawing_fidelity
from sketch2scene.sketch.files import load_sketch
from sketch2scene.sketch.legend import default_legend
from sketch2scene.sketch.paper import estimate_paper, white_balance
from sketch2scene.sketch.read import read_picture
from sketch2scene.sketch.warp import warp_to_ground
from sketch2scene.synth.messy import STYLES, draw_messy, meets, score_world

SEED = 5  # not a seed the reader was tuned on
SIDE = 384
READABLE = [s for s in STYLES if s != "purple_pond"]


def read_and_score(path, truth, view, legend_path=None) -> dict:
    """Read the sketch file and build its world as `sketch2scene sketch` does (193
    grid), then score that world against the truth (synth.messy.score_world)."""
    opts = SketchOptions(view=view, grid_resolution=193, deskew="page_quad" in truth.notes)
    sketch = load_sketch(Path(path), opts, legend_path)
    _, built = sketch_world(sketch, opts)
    return score_world(built.world, truth, view, sketch.shape, [w.code for w in sketch.warnings + built.warnings])


def _size(style):
    return (SIDE, SIDE * 3 // 4) if style == "light_marker" else (SIDE, SIDE)


@pytest.mark.parametrize("style", READABLE)
def test_messy_sketch_meets_the_targets_top_view(tmp_path, style):
    truth = draw_messy(style, SEED, _size(style))
    score = read_and_score(truth.save(tmp_path / style), truth, "top")
    assert all(meets(score).values()), (meets(score), score)
    assert "S2S-W120" not in score["warnings"], score["warnings"]


@pytest.mark.parametrize("style", ["paint", "phone_photo", "pencil_outlines"])
def test_iso_view_agrees_with_top(tmp_path, style):
    truth = draw_messy(style, SEED, _size(style))
    path = truth.save(tmp_path / style)
    top = read_and_score(path, truth, "top")
    iso = read_and_score(path, truth, "iso")
    assert abs(iso["water_iou"] - top["water_iou"]) <= 0.05, (top, iso)
    assert iso["water_iou"] >= 0.85 and iso["extra_bridges"] == 0
    assert iso["building_recall"] >= 0.9 and iso["building_precision"] >= 0.9, iso


def test_generator_is_seeded_and_its_truth_is_the_layout_not_the_picture():
    a, b = draw_messy("crayon", 3, (200, 200)), draw_messy("crayon", 3, (200, 200))
    assert np.array_equal(a.rgb, b.rgb) and all(np.array_equal(a.masks[k], b.masks[k]) for k in a.masks)
    assert not np.array_equal(a.rgb, draw_messy("crayon", 4, (200, 200)).rgb)
    # The truth of a hollow-outline drawing is the houses' full area, not the ink.
    h = draw_messy("hollow_outlines", 0, (256, 256))
    x0, y0, x1, y1 = (int(round(v)) for v in h.buildings[0])
    cy, cx = (y0 + y1) // 2, (x0 + x1) // 2
    assert h.masks["building"][cy, cx] and h.rgb[cy, cx].min() > 230, "inside an outline: truth set, paper drawn"
    assert len(h.buildings) == 6 and h.bridges == 1


def test_unknown_color_warns_with_its_share_and_a_legend_fixes_it(tmp_path):
    truth = draw_messy("purple_pond", SEED, (SIDE, SIDE))
    path = truth.save(tmp_path / "purple")
    sketch = load_sketch(path)
    w120 = [w for w in sketch.warnings if w.code == "S2S-W120"]
    assert len(w120) == 1 and "% of the page" in w120[0].message and "--legend" in w120[0].message
    share = sketch.reading["unmatched"][0]["share"]
    assert abs(share - truth.masks["water"].mean()) < 0.03, (share, truth.masks["water"].mean())
    assert not sketch.mask("water").any(), "purple is no water without a legend"
    legend = {"format": "sketch2scene.legend/1", "categories": [
        {"name": "water", "colors": [sketch.reading["unmatched"][0]["hex"]]},
        *({"name": n, "colors": ["#%02x%02x%02x" % c]} for n, c in SKETCH_DEFAULT_LEGEND.items() if n != "water")]}
    (tmp_path / "legend.json").write_text(json.dumps(legend))
    score = read_and_score(path, truth, "top", tmp_path / "legend.json")
    assert score["water_iou"] >= 0.85 and "S2S-W120" not in score["warnings"], score


def test_paper_and_light_are_divided_out():
    h, w = 120, 160
    yy, xx = np.mgrid[0:h, 0:w]
    light = 0.6 + 0.4 * xx / w  # a lamp on the right
    paper = np.array([180, 170, 150]) / 255.0
    img = paper * light[..., None]
    img[40:80, 30:70] *= np.array([40, 100, 220]) / 255.0  # blue ink, multiplied
    rgb = (np.clip(img, 0, 1) * 255).astype(np.uint8)
    est = estimate_paper(rgb)
    wb = white_balance(rgb, est)
    assert est.unevenness > 0.2
    assert np.abs(wb[:, 100:] - 1.0).max() < 0.06 and np.abs(wb[:, :20] - 1.0).max() < 0.06, "paper is white everywhere"
    assert np.abs(wb[60, 50] * 255 - np.array([40, 100, 220])).max() < 20, "ink keeps its color"


def test_a_clean_white_sketch_keeps_its_exact_colors():
    rgb = np.full((64, 64, 3), 255, np.uint8)
    rgb[10:50, 10:50] = (40, 100, 220)
    assert np.array_equal((white_balance(rgb, estimate_paper(rgb)) * 255).round().astype(np.uint8), rgb)


def test_light_marker_blue_is_water_and_gray_paper_is_not_road():
    im = Image.new("RGB", (200, 200), (176, 172, 164))  # gray paper
    d = ImageDraw.Draw(im)
    d.rectangle([20, 20, 90, 180], fill=(111 * 176 // 255, 168 * 172 // 255, 220 * 164 // 255))  # light marker on it
    d.rectangle([120, 20, 150, 180], fill=(105, 105, 108))  # a gray marker road
    r = read_picture(np.asarray(im), default_legend())
    water, road = r.cat == 0, r.cat == 1
    assert water[25:175, 25:85].mean() > 0.97 and road[25:175, 125:145].mean() > 0.97
    assert not road[:, :100].any() and not road[:, 160:].any(), "paper is no road"


def test_hollow_outlines_are_filled_and_said_so():
    im = Image.new("RGB", (240, 240), "white")
    d = ImageDraw.Draw(im)
    for k in range(3):
        d.rectangle([20 + 70 * k, 80, 70 + 70 * k, 130], outline=(245, 205, 40), width=3)
    d.ellipse([60, 160, 180, 230], outline=(40, 100, 220), width=3)  # a lake drawn as an outline
    r = read_picture(np.asarray(im), default_legend())
    assert (r.cat[90:120, 30:60] == 3).all() and (r.cat[90:120, 170:200] == 3).all()
    assert (r.cat[185:205, 100:140] == 0).all()
    assert any(w.code == "S2S-W122" for w in r.warnings)


def test_thin_lines_text_and_rulings_are_no_areas():
    im = Image.new("RGB", (256, 256), (252, 251, 248))
    d = ImageDraw.Draw(im)
    for y in range(10, 256, 14):  # lined paper
        d.line([(0, y), (255, y)], fill=(150, 180, 220), width=1)
    d.line([(30, 30), (220, 200)], fill=(90, 90, 90), width=1)  # a pencil line
    d.text((40, 200), "coast town", fill=(35, 35, 60), font_size=24)
    d.rectangle([100, 60, 160, 100], fill=(128, 128, 128))  # one real gray area
    r = read_picture(np.asarray(im), default_legend())
    assert (r.cat[65:95, 105:155] == 1).all()
    r.cat[60:101, 100:161] = -1
    assert (r.cat >= 0).sum() < 30, np.unique(r.cat, return_counts=True)
    assert r.ruled >= 4


def test_a_legend_box_is_a_key_not_scene_content():
    truth = draw_messy("legend_box", SEED, (SIDE, SIDE))
    r = read_picture(truth.rgb, default_legend())
    x0, y0, x1, y1 = truth.notes["legend_box_px"]
    assert r.key_box is not None and any(w.code == "S2S-W127" for w in r.warnings)
    assert not (r.cat[y0 + 3:y1 - 2, x0 + 3:x1 - 2] >= 0).any()


def test_overlapping_inks_make_one_bridge_not_a_house():
    im = Image.new("RGB", (240, 240), "white")
    d = ImageDraw.Draw(im)
    d.rectangle([0, 100, 239, 140], fill=(111, 168, 220))  # light blue river
    d.rectangle([105, 0, 135, 239], fill=(160, 160, 160))  # light gray road over it
    arr = np.asarray(im).astype(np.float32) / 255
    deck = np.zeros(arr.shape[:2], bool)
    deck[90:150, 100:140] = True
    arr[deck] *= np.array([246, 178, 107]) / 255  # light orange deck, a marker over both
    r = read_picture((arr * 255).astype(np.uint8), default_legend())
    assert not (r.cat == 3).any(), "the mix of inks is no building"
    assert (r.cat[95:145, 110:130] >= 0).all()


def test_drawing_fidelity_lists_dropped_categories_and_implausible_roads(tmp_path):
    img = np.full((200, 200, 3), 255, np.uint8)
    img[:, :150] = (128, 128, 128)  # three quarters of the page gray
    img[10:30, 170:190] = (40, 100, 220)
    path = tmp_path / "g.png"
    Image.fromarray(img).save(path)
    from sketch2scene.defaults import SketchOptions

    opts = SketchOptions(view="top", grid_resolution=65)
    sketch = load_sketch(path, opts)
    layout = warp_to_ground(sketch, opts)
    nothing = {k: np.zeros(layout.seen.shape, bool) for k in ("water", "road", "building", "tree")}
    report, problems = drawing_fidelity(sketch, layout, nothing, 0, [])
    codes = [p.code for p in problems]
    assert "S2S-W125" in codes, codes
    assert set(report["dropped"]) >= {"road", "water"}
    assert report["categories"]["road"]["read_share"] > 0.7 and report["categories"]["road"]["iou"] == 0.0


def test_deskew_finds_the_page_and_leaves_a_plain_drawing_alone(tmp_path):
    from sketch2scene.defaults import SketchOptions
    from sketch2scene.sketch.paper import find_page

    photo = draw_messy("photo_on_desk", SEED, (256, 256))
    quad = find_page(photo.rgb)
    assert quad is not None and np.abs(quad - np.array(photo.notes["page_quad"])).max() < 6, (quad, photo.notes)
    plain = draw_messy("paint", SEED, (256, 256))
    assert find_page(plain.rgb) is None
    sketch = load_sketch(plain.save(tmp_path / "plain"), SketchOptions(deskew=True))
    assert "S2S-W128" in [w.code for w in sketch.warnings] and sketch.shape == (256, 256)


def test_a_custom_legend_category_nothing_carries_is_reported(tmp_path):
    from sketch2scene.defaults import SketchOptions

    legend = {"format": "sketch2scene.legend/1", "categories": [{"name": "water", "colors": ["#2864dc"]},
                                                                {"name": "pine", "colors": ["#004000"]}]}
    (tmp_path / "legend.json").write_text(json.dumps(legend))
    img = np.full((120, 120, 3), 255, np.uint8)
    img[20:100, 20:100] = (40, 100, 220)
    Image.fromarray(img).save(tmp_path / "s.png")
    opts = SketchOptions(view="top", grid_resolution=65)
    sketch = load_sketch(tmp_path / "s.png", opts, tmp_path / "legend.json")
    layout = warp_to_ground(sketch, opts)
    got = {k: np.zeros(layout.seen.shape, bool) for k in ("water", "road", "building", "tree")}
    got["water"] = layout.mask("water").copy()
    report, problems = drawing_fidelity(sketch, layout, got, 0, [])
    assert report["dropped"] == ["pine"] and report["categories"]["water"]["iou"] == 1.0
    assert [p.code for p in problems] == ["S2S-W126"] and "pine" in problems[0].message
