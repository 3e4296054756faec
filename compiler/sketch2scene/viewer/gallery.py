"""`make docs-images`: the pictures of the README and docs/gallery.md, generated from
the example sketches: each sketch built into a bundle, its contact sheet, and the
bundle in the 3D viewer (headless Chromium); the README's sketch -> bundle -> viewer
strip. python -m sketch2scene.viewer.gallery [IMAGES_DIR] [--work DIR]"""
from __future__ import annotations

import argparse
import io
import sys
from pathlib import Path

from PIL import Image, ImageDraw

PROMPTS = {"river-village.png": "a village by a river", "lake-town.png": "a town by a lake",
           "houses-only.png": "a few houses", "crossroads.png": "a crossroads by a stream"}
VIEW_PX = (960, 600)


def _fit(img: Image.Image, height: int) -> Image.Image:
    img = img.convert("RGB")
    return img.resize((round(img.width * height / img.height), height), Image.LANCZOS)


def _strip(panels: list[tuple[str, Image.Image]], height: int = 360) -> Image.Image:
    """Pictures side by side, each labelled above, arrows between them."""
    pad, label_h, arrow_w = 12, 26, 40
    fitted = [(label, _fit(img, height)) for label, img in panels]
    width = sum(img.width for _, img in fitted) + arrow_w * (len(fitted) - 1) + 2 * pad
    out = Image.new("RGB", (width, height + label_h + 2 * pad), "white")
    d = ImageDraw.Draw(out)
    x = pad
    for k, (label, img) in enumerate(fitted):
        d.text((x, pad), label, fill=(30, 30, 30), font_size=18)
        out.paste(img, (x, pad + label_h))
        x += img.width
        if k < len(fitted) - 1:
            y = pad + label_h + height // 2
            d.line([(x + 8, y), (x + arrow_w - 8, y)], fill=(60, 60, 60), width=3)
            d.polygon([(x + arrow_w - 8, y - 7), (x + arrow_w - 8, y + 7), (x + arrow_w - 1, y)], fill=(60, 60, 60))
            x += arrow_w
    return out


def _save(img: Image.Image, path: Path, max_width: int | None = None) -> None:
    if max_width and img.width > max_width:
        img = img.resize((max_width, round(img.height * max_width / img.width)), Image.LANCZOS)
    path.parent.mkdir(parents=True, exist_ok=True)
    # 256 colours, dithered: a third of the bytes, for pictures committed to the repository.
    img.convert("RGB").quantize(256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.FLOYDSTEINBERG).save(path, optimize=True)
    print(f"wrote {path} ({path.stat().st_size // 1024} KiB)", flush=True)


def main(argv=None) -> int:
    """python -m sketch2scene.viewer.gallery [IMAGES_DIR] [--work DIR]: the pictures, rebuilt."""
    from ..bundle.writer import write_bundle
    from ..defaults import SketchOptions
    from ..jsonio import schemas_dir
    from ..progress import StageProgress
    from ..sketch.build import compile_sketch
    from ..sketch.files import load_sketch
    from .shot import screenshot

    root = schemas_dir().parent
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("images", nargs="?", type=Path, default=root / "docs" / "images", help="folder for the pictures")
    p.add_argument("--work", type=Path, default=Path("build") / "docs-images", help="folder for the bundles built")
    p.add_argument("--doc", type=Path, default=root / "docs" / "gallery.md", help="gallery page to write")
    args = p.parse_args(argv)
    sketches = sorted((root / "examples" / "sketches").glob("*.png"))
    rows = []
    for path in sketches:
        print(f"{path.name}", flush=True)
        opts = SketchOptions(seed=0, prompt=PROMPTS.get(path.name, ""))
        with StageProgress() as progress:
            result = compile_sketch(load_sketch(path, opts), opts, on_stage=progress)
            progress("write")
            bundle = args.work / path.stem
            write_bundle(result.compile.bundle, bundle)
            progress("viewer")
            shot = screenshot(bundle, size_px=VIEW_PX)
        if shot.errors or not shot.pngs:
            print(f"viewer failed on {bundle}: {shot.errors}", file=sys.stderr)
            return 1
        viewer = Image.open(io.BytesIO(shot.pngs[0]))
        gallery = args.images / "gallery"
        _save(Image.open(path), gallery / f"{path.stem}-sketch.png", 512)
        _save(Image.open(bundle / "previews" / "contact-sheet.png"), gallery / f"{path.stem}-contact-sheet.png", 1400)
        _save(viewer, gallery / f"{path.stem}-viewer.png")
        report = result.compile.bundle.report["sketch"]
        rows.append((path, report, result.fidelity))
        if path.name == "river-village.png":
            _save(_strip([("sketch (examples/sketches/river-village.png)", Image.open(path)),
                          ("bundle: splat and placements (previews/)", Image.open(bundle / "previews" / "splat.png")),
                          ("sketch2scene view", viewer)]), args.images / "sketch-bundle-viewer.png", 1600)
            _save(viewer, args.images / "viewer.png")
    lines = ["# Gallery", "",
             "The example sketches of `examples/sketches/`, each built with `sketch2scene sketch` (seed 0, the prompt "
             "given), its contact sheet (the sketch, the concept image, the compiled scene rendered with the same "
             "camera, the splat and the placements) and the bundle in `sketch2scene view`. Generated by "
             "`make docs-images`.", ""]
    for path, report, fidelity in rows:
        iou = ", ".join(f"{role} {f['iou']:.2f}" for role, f in fidelity.items())
        lines += [f"## {path.name}", "",
                  f"Prompt \"{PROMPTS.get(path.name, '')}\": style {report['style']}; built "
                  + ", ".join(f"{v} {k}" for k, v in report["built"].items())
                  + f"; layout fidelity (IoU) {iou or 'none'}.", "",
                  f"| sketch | in the viewer |", "|---|---|",
                  f"| ![{path.stem} sketch](images/gallery/{path.stem}-sketch.png) | "
                  f"![{path.stem} in the viewer](images/gallery/{path.stem}-viewer.png) |", "",
                  f"![{path.stem} contact sheet](images/gallery/{path.stem}-contact-sheet.png)", ""]
    args.doc.write_text("\n".join(lines))
    print(f"wrote {args.doc}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
