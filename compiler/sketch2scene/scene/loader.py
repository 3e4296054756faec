"""Load and check a scene folder (format sketch2scene.scene/1).

The only module that reads scene files. Every problem raises S2SError naming the
file, the field (JSON pointer) and the value; nothing is written by loading.
"""
from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image

from .. import jsonio
from ..defaults import CLASS_TO_CATEGORY
from ..errors import Problem, S2SError, fail
from ..geometry.camera import OrthoCamera

SCENE_FORMAT = "sketch2scene.scene/1"
MAX_SCENE_PIXELS = 4096 * 4096  # documented limit (docs/trust-model.md); memory measured near it
SCENE_FILE = "scene.json"


@dataclass
class Scene:
    """A loaded scene. Images are (H, W[, C]) with row 0 at the top of the picture."""

    root: Path
    camera: OrthoCamera
    basemap: np.ndarray  # uint8 (H, W, 3)
    reference: np.ndarray | None  # uint8 (H, W, 3)
    depth: np.ndarray  # float64 (H, W), meters along the view (or affine units); NaN = no terrain
    depth_kind: str  # "metric", "affine" or "disparity"
    labels: np.ndarray  # uint8 (H, W), index into classes, 255 = unknown
    classes: list[str]
    objects_path: Path | None
    terrain_size_m: tuple[float, float] | None
    seed: int
    prompt: str
    doc: dict[str, Any] = field(default_factory=dict)
    instances: list = field(default_factory=list)  # objects_loader.Instance
    instance_problems: list[Problem] = field(default_factory=list)
    key_warnings: list[Problem] = field(default_factory=list)  # S2S-W110: keys scene.json's schema does not know
    input_sha256: dict[str, str] = field(default_factory=dict)  # scene-relative path -> sha256 of every file read

    @property
    def valid(self) -> np.ndarray:
        """Pixels that carry terrain: finite depth and a known label.

        Returns
        -------
        (H, W) bool
            Row 0 = top of the image.
        """
        return np.isfinite(self.depth) & (self.labels != 255)


def _resolve(root: Path, rel: Any, pointer: str) -> Path:
    if not isinstance(rel, str) or not rel:
        raise fail("S2S-E103", "path must be a non-empty string", file=SCENE_FILE, pointer=pointer, actual=rel)
    if rel.startswith("/") or "\\" in rel or (len(rel) > 1 and rel[1] == ":") or ".." in Path(rel).parts:
        raise fail("S2S-E109", "path leaves the scene folder", file=SCENE_FILE, pointer=pointer, actual=rel)
    path = (root / rel)
    try:
        real = path.resolve()
        inside = real.is_relative_to(root.resolve())
        exists = real.is_file()
    except OSError as exc:  # a name too long, a loop of links: not a file we can read
        raise fail("S2S-E104", f"file cannot be reached: {exc.strerror or exc}", file=SCENE_FILE, pointer=pointer,
                   actual=rel[:200]) from None
    if not inside:
        raise fail("S2S-E109", "path leaves the scene folder through a symbolic link", file=SCENE_FILE, pointer=pointer, actual=rel)
    if not exists:
        raise fail("S2S-E104", "file does not exist", file=SCENE_FILE, pointer=pointer, actual=rel[:200])
    return path


def _open_image(path: Path, rel: str) -> Image.Image:
    try:
        image = Image.open(path)
    except Image.DecompressionBombError as exc:
        raise fail("S2S-E110", f"image too large (refused before decoding): {exc}", file=rel,
                   expected=f"<= {MAX_SCENE_PIXELS} pixels") from None
    except Exception as exc:
        raise fail("S2S-E105", f"not a readable image: {exc}", file=rel) from None
    w, h = image.size
    if w * h > MAX_SCENE_PIXELS:
        raise fail("S2S-E110", "image too large", file=rel, actual=[w, h], expected=f"<= {MAX_SCENE_PIXELS} pixels")
    return image


def _pixels(image: Image.Image, rel: str, mode: str | None) -> np.ndarray:
    try:
        image.load()
        if mode is not None:
            image = image.convert(mode)
        return np.asarray(image)
    except Exception as exc:
        raise fail("S2S-E105", f"image data is corrupt: {exc}", file=rel) from None


def _check_size(array: np.ndarray, shape: tuple[int, int], rel: str) -> None:
    if array.shape[:2] != shape:
        raise fail("S2S-E106", "image size differs from the basemap's", file=rel,
                   actual=[array.shape[1], array.shape[0]], expected=[shape[1], shape[0]])


def load_depth(path: Path, rel: str, spec: dict[str, Any]) -> np.ndarray:
    """A scene's depth image from OpenEXR, .npy or 16-bit PNG, its size checked before decoding.

    Parameters
    ----------
    path : Path
        The file (.exr: channel Z, depth, Y or R, or its only one; .npy: a 2-D
        numeric array; .png: 16-bit gray).
    rel : str
        Its scene-relative path, named in the errors (S2S-E105, S2S-E110).
    spec : dict
        scene.json's "depth" entry; a PNG needs its scale_m and offset_m (S2S-E103).

    Returns
    -------
    (H, W) float64
        Depth as stored (meters along the view for a metric depth, the kind's units
        otherwise; a PNG's codes mapped to offset_m + scale_m * code), row 0 = top.
    """
    suffix = path.suffix.lower()
    try:
        if suffix == ".exr":
            import OpenEXR

            with OpenEXR.File(str(path), header_only=True) as exr:
                (x0, y0), (x1, y1) = exr.header()["dataWindow"]
            if (x1 - x0 + 1) * (y1 - y0 + 1) > MAX_SCENE_PIXELS:
                raise fail("S2S-E110", "depth image too large", file=rel, actual=[int(x1 - x0 + 1), int(y1 - y0 + 1)])
            with OpenEXR.File(str(path), separate_channels=True) as exr:
                channels = exr.channels()
                name = next((c for c in ("Z", "depth", "Y", "R") if c in channels), None)
                if name is None and len(channels) == 1:
                    name = next(iter(channels))
                if name is None:
                    raise fail("S2S-E105", "EXR has no Z, depth, Y or R channel", file=rel, actual=sorted(channels))
                depth = np.asarray(channels[name].pixels, dtype=np.float64)
        elif suffix == ".npy":
            with open(path, "rb") as fh:
                version = np.lib.format.read_magic(fh)
                reader = np.lib.format.read_array_header_1_0 if version == (1, 0) else np.lib.format.read_array_header_2_0
                shape, _, dtype = reader(fh)
            if len(shape) != 2 or dtype.kind not in "fiu":
                raise fail("S2S-E105", "depth .npy must be a 2-D numeric array", file=rel, actual=[list(shape), str(dtype)])
            if shape[0] * shape[1] > MAX_SCENE_PIXELS:
                raise fail("S2S-E110", "depth array too large", file=rel, actual=list(shape))
            depth = np.load(path, allow_pickle=False).astype(np.float64)
        elif suffix == ".png":
            image = _open_image(path, rel)
            if image.mode not in ("I;16", "I;16B", "I;16L", "I"):
                raise fail("S2S-E105", "depth PNG must be 16-bit grayscale", file=rel, actual=image.mode)
            if "scale_m" not in spec or "offset_m" not in spec:
                raise fail("S2S-E103", "a 16-bit PNG depth needs scale_m and offset_m", file=SCENE_FILE, pointer="/depth")
            raw = _pixels(image, rel, None).astype(np.float64)
            depth = spec["offset_m"] + spec["scale_m"] * raw
        else:
            raise fail("S2S-E105", "depth must be .exr, .npy or .png", file=rel, actual=suffix)
    except S2SError:
        raise
    except Exception as exc:
        raise fail("S2S-E105", f"depth file cannot be decoded: {exc}", file=rel) from None
    if depth.ndim != 2:
        raise fail("S2S-E105", "depth must have one channel", file=rel, actual=list(depth.shape))
    return depth


def load_scene(root: Path) -> Scene:
    """Read and check a scene folder (scene.json, the basemap, depth, labels and
    objects.json; docs/scene-format.md).

    Returns
    -------
    Scene
        Pictures as arrays (depth (H, W) float, labels (H, W), reference image
        (H, W, 3) uint8), the camera, the instances.

    Raises
    ------
    S2SError
        With every problem found, each with its code, file and JSON pointer.
    """
    root = Path(root)
    scene_file = root / SCENE_FILE
    try:
        data = jsonio.read_regular(scene_file, limit=jsonio.MAX_JSON_BYTES, what="scene.json", too_large_code="S2S-E110")
    except OSError as exc:
        raise fail("S2S-E101", f"cannot read scene.json: {exc.strerror or exc}", file=str(scene_file)) from None
    doc = jsonio.parse_json(data, file=SCENE_FILE, code="S2S-E102")
    if not isinstance(doc, dict):
        raise fail("S2S-E103", "scene.json is not an object", file=SCENE_FILE, pointer="/")
    problems = jsonio.schema_problems(doc, "scene.schema.json", file=SCENE_FILE, code="S2S-E103")
    if problems:
        # Report the actual value for each offending field.
        raise S2SError([Problem(p.code, p.message, file=p.file, pointer=p.pointer, actual=_at(doc, p.pointer)) for p in problems])
    key_warnings = [Problem("S2S-W110", f"scene.json has a key the format does not know; it is ignored"
                            + (f" (did you mean {guess!r}?)" if guess else ""), file=SCENE_FILE, pointer=pointer)
                    for pointer, guess in jsonio.unknown_keys(doc, "scene.schema.json")]
    cam = doc["camera"]
    for key in ("azimuth_deg", "elevation_deg", "pixel_size_m"):
        if not math.isfinite(cam[key]):
            raise fail("S2S-E103", "camera value is not finite", file=SCENE_FILE, pointer=f"/camera/{key}", actual=cam[key])

    for key in ("scale", "shift", "offset"):
        if key in doc["depth"] and not math.isfinite(doc["depth"][key]):
            raise fail("S2S-E103", "depth calibration value is not finite", file=SCENE_FILE, pointer=f"/depth/{key}",
                       actual=doc["depth"][key])
    if "shift" in doc["depth"] and doc["depth"]["kind"] != "disparity":
        raise fail("S2S-E103", "a depth shift applies to disparity only", file=SCENE_FILE, pointer="/depth/shift",
                   actual=doc["depth"]["kind"], expected="disparity")

    basemap_rel = doc["images"]["basemap"]
    basemap_img = _open_image(_resolve(root, basemap_rel, "/images/basemap"), basemap_rel)
    basemap = _pixels(basemap_img, basemap_rel, "RGB")
    shape = basemap.shape[:2]
    reference = None
    if "reference" in doc["images"]:
        ref_rel = doc["images"]["reference"]
        reference = _pixels(_open_image(_resolve(root, ref_rel, "/images/reference"), ref_rel), ref_rel, "RGB")
        _check_size(reference, shape, ref_rel)

    depth_rel = doc["depth"]["path"]
    depth = load_depth(_resolve(root, depth_rel, "/depth/path"), depth_rel, doc["depth"])
    _check_size(depth, shape, depth_rel)

    labels_rel = doc["terrain_labels"]["path"]
    labels_img = _open_image(_resolve(root, labels_rel, "/terrain_labels/path"), labels_rel)
    if labels_img.mode not in ("L", "P"):
        raise fail("S2S-E105", "terrain labels must be an 8-bit single-channel PNG", file=labels_rel, actual=labels_img.mode, expected="L")
    labels = _pixels(labels_img, labels_rel, None).astype(np.uint8)
    _check_size(labels, shape, labels_rel)
    classes = list(doc["terrain_labels"]["classes"])
    for k, name in enumerate(classes):
        if name not in CLASS_TO_CATEGORY:
            raise fail("S2S-E108", "unknown terrain class", file=SCENE_FILE, pointer=f"/terrain_labels/classes/{k}",
                       actual=name, expected=sorted(CLASS_TO_CATEGORY))
    bad = (labels != 255) & (labels >= len(classes))
    if bad.any():
        ys, xs = np.nonzero(bad)
        raise fail("S2S-E108", f"label value out of range at {int(bad.sum())} pixels", file=labels_rel,
                   pointer=f"pixel ({int(xs[0])}, {int(ys[0])})", actual=int(labels[ys[0], xs[0]]), expected=f"0..{len(classes) - 1} or 255")

    depth = np.where(np.isfinite(depth), depth, np.nan)
    valid = np.isfinite(depth) & (labels != 255)
    if not valid.any():
        raise fail("S2S-E107", "no pixel has both a finite depth and a terrain label", file=depth_rel)
    finite = depth[valid]
    if np.abs(finite).max() > 1e7:
        raise fail("S2S-E107", "depth values are implausibly large", file=depth_rel, actual=float(np.abs(finite).max()), expected="|depth| <= 1e7")

    objects_path = None
    if "objects" in doc:
        objects_path = _resolve(root, doc["objects"]["path"], "/objects/path")
    size = doc.get("terrain", {}).get("size_m")
    h, w = shape
    camera = OrthoCamera(math.radians(cam["azimuth_deg"]), math.radians(cam["elevation_deg"]), float(cam["pixel_size_m"]),
                         tuple(float(v) for v in cam["center_m"]), w, h)
    instances, instance_problems = [], []
    if objects_path is not None:
        from .objects_loader import load_instances

        instances, instance_problems = load_instances(objects_path, root, shape)
    read = {SCENE_FILE: data}
    for rel in {basemap_rel, depth_rel, labels_rel, doc["images"].get("reference"), doc.get("objects", {}).get("path")} - {None}:
        read[rel] = (root / rel).read_bytes()
    hashes = {rel: hashlib.sha256(content).hexdigest() for rel, content in sorted(read.items())}
    return Scene(root=root, camera=camera, basemap=basemap, reference=reference, depth=depth,
                 depth_kind=doc["depth"]["kind"], labels=labels, classes=classes, objects_path=objects_path,
                 terrain_size_m=tuple(float(v) for v in size) if size else None, seed=int(doc.get("seed", 0)),
                 prompt=str(doc.get("prompt", "")), doc=doc, instances=instances, instance_problems=instance_problems,
                 key_warnings=key_warnings, input_sha256=hashes)


def _at(doc: Any, pointer: str | None) -> Any:
    node = doc
    for part in (pointer or "/").strip("/").split("/"):
        if not part:
            continue
        try:
            node = node[int(part)] if isinstance(node, list) else node[part.replace("~1", "/").replace("~0", "~")]
        except (KeyError, IndexError, ValueError, TypeError):
            return None
    return node if isinstance(node, (int, float, str, bool)) or node is None else str(node)[:80]
