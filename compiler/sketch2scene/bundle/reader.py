"""Bundle reader: files -> model. Validates first, so it never decodes an unchecked file."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..errors import S2SError
from . import codecs
from .manifest import layers_from_json, model_from_documents
from .model import Bundle, Terrain


def read_bundle(root: Path) -> Bundle:
    """Load a bundle folder into the model; raises S2SError listing every problem."""
    from .validate import check_bundle

    ctx = check_bundle(Path(root))
    errors = [p for p in ctx.problems if p.is_error]
    if errors:
        raise S2SError([_in_bundle(p, Path(root)) for p in errors])
    m, files = ctx.manifest, ctx.read
    t = m["terrain"]
    if "tiles" in t:
        from ..errors import fail

        raise fail("S2S-E004", "a tiled world (format sketch2scene.bundle/1.1), not a single-terrain bundle: "
                   "this command reads one terrain (bundle.tiles.read_world reads worlds)", file="manifest.json",
                   pointer="/format", actual=m["format"], expected="sketch2scene.bundle/1")
    r = t["heightmap"]["resolution"]
    heights = codecs.decode_r16(files(t["heightmap"]["path"]), r)
    n_layers = len(t["layers"])
    # The validator already decoded (and checked) every splatmap: its used channels go
    # into one (A, A, L) array, rows flipped to south-first, in one copy.
    a = t["alphamap_resolution"]
    splat = np.empty((a, a, n_layers), np.uint8)
    for k, s in enumerate(t["splatmaps"]):
        used = min(4, n_layers - 4 * k)
        splat[:, :, 4 * k : 4 * k + used] = ctx.splat_rgba[s["path"]][::-1, :, :used]
    terrain = Terrain(
        position_m=tuple(float(v) for v in t["position"]),
        size_m=tuple(float(v) for v in t["size"]),
        heights=heights,
        splat=splat,
        layers=layers_from_json(t["layers"]),
        heightmap_copies=tuple(c["encoding"] for c in t.get("heightmap_copies", [])),
    )
    densities = {d["name"]: codecs.decode_gray8(files(d["density"]["path"])) for d in m["details"]}
    generated = {t["heightmap"]["path"], *(c["path"] for c in t.get("heightmap_copies", [])), m["placements"], m["report"], *(s["path"] for s in t["splatmaps"]),
                 *(d["density"]["path"] for d in m["details"])}
    blobs = {rel: files(rel) for rel in sorted(m["files"]) if rel not in generated}
    report = json.loads(files(m["report"]))
    return model_from_documents(m, ctx.placements, terrain, densities, blobs, report)


def _in_bundle(problem, root: Path):
    """The problem with its file named under the bundle folder (manifest.json ->
    BUNDLE/manifest.json): a command's user may not know which folder was read."""
    import dataclasses

    if not problem.file or Path(problem.file).is_absolute() or Path(problem.file) == root:
        return problem
    return dataclasses.replace(problem, file=str(root / problem.file))
